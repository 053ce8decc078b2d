"""The whole job in one call: scene and instruction → problem → parallel plan → verdict."""

from __future__ import annotations

import time

from llmmap.domain import bimanual_domain
from llmmap.execute.executor import ExecutionReport
from llmmap.execute.ground_truth import validate
from llmmap.llm.registry import LlmOptions, is_builtin, open_model
from llmmap.pddl.check import check_problem
from llmmap.pddl.writer import problem_to_pddl
from llmmap.plan.model import ParallelPlan
from llmmap.plan.parallel import DEFAULT_MODE, ParallelMode, ParallelRule
from llmmap.plan.planners import DEFAULT_TIMEOUT_S, get_planner
from llmmap.problem.llm_writer import LlmProblemWriter, WriterMode
from llmmap.problem.repair import DEFAULT_MAX_REPAIRS, Attempt, write_with_repairs
from llmmap.problem.writer import get_writer
from llmmap.scene.model import Frozen
from llmmap.tasks.model import Task

DEFAULT_PLANNER = "optimal"
BUILTIN = "builtin"


class PlanningRun(Frozen):
    """What one run produced: the written problem, the plan, the executor's verdict, timings.

    `writer_s` is the time spent writing the problem (the LLM's seconds, all attempts),
    `planner_s` the planners' seconds over all attempts, `total_s` the wall time."""

    family: str
    seed: int
    writer: str
    problem_pddl: str | None  # None for LLM-direct, which writes no problem
    plan: ParallelPlan
    report: ExecutionReport
    writer_s: float
    planner_s: float
    total_s: float
    attempts: tuple[Attempt, ...] = ()


def problem_name(task: Task) -> str:
    return f"{task.family.replace('-', '_')}_seed{task.seed}"


def _finish(
    task: Task, plan: ParallelPlan, start: float, parallel: ParallelMode, **fields
) -> PlanningRun:
    total = time.perf_counter() - start
    plan = plan.model_copy(update={"stats": plan.stats.model_copy(update={"total_s": total})})
    return PlanningRun(
        family=task.family,
        seed=task.seed,
        plan=plan,
        report=validate(task, plan, parallel),
        total_s=total,
        **fields,
    )


def plan_task(
    task: Task,
    llm: str = BUILTIN,
    planner: str = DEFAULT_PLANNER,
    timeout: float = DEFAULT_TIMEOUT_S,
    llm_options: LlmOptions | None = None,
    llm_mode: WriterMode = WriterMode.PROBLEM,
    max_repairs: int = DEFAULT_MAX_REPAIRS,
    parallel: ParallelMode = DEFAULT_MODE,
) -> PlanningRun:
    """Write the problem for the task, plan it, and execute the plan against the true task.

    With `llm="builtin"` the embedded translator writes the problem; otherwise the named
    model does, and parse, check and planner errors go back to it at most `max_repairs`
    times.  `parallel` is the step rule for the planner and the executor: under `safe` the
    scene's coordinates keep the arms apart."""
    start = time.perf_counter()
    domain = bimanual_domain()
    solver = get_planner(planner)
    rule = ParallelRule.from_scene(task.scene, parallel)
    if is_builtin(llm):
        problem = get_writer(BUILTIN).write(task.scene, task.instruction, problem_name(task))
        check_problem(domain, problem)
        written = time.perf_counter()
        plan = solver.solve(domain, problem, timeout, rule)
        return _finish(
            task,
            plan,
            start,
            parallel,
            writer=BUILTIN,
            problem_pddl=problem_to_pddl(problem),
            writer_s=written - start,
            planner_s=plan.stats.planner_s,
        )
    with open_model(llm, llm_options) as model:
        run = write_with_repairs(
            LlmProblemWriter(model, llm_mode),
            task.scene,
            task.instruction,
            problem_name(task),
            lambda problem: solver.solve(domain, problem, timeout, rule),
            max_repairs,
        )
    return _finish(
        task,
        run.plan,
        start,
        parallel,
        writer=llm,
        problem_pddl=problem_to_pddl(run.problem),
        writer_s=run.llm_s,
        planner_s=run.planner_s,
        attempts=run.attempts,
    )


def plan_task_directly(
    task: Task,
    llm: str,
    llm_options: LlmOptions | None = None,
    parallel: ParallelMode = DEFAULT_MODE,
) -> PlanningRun:
    """The LLM-direct baseline: the model writes the two-hand plan itself; no planner.  The
    executor judges it under `parallel`."""
    from llmmap.plan.llm_direct import LlmDirectPlanner

    start = time.perf_counter()
    with open_model(llm, llm_options) as model:
        run = LlmDirectPlanner(model).plan(task.scene, task.instruction)
    return _finish(
        task,
        run.plan,
        start,
        parallel,
        writer=llm,
        problem_pddl=None,
        writer_s=run.llm_s,
        planner_s=0.0,
        attempts=run.attempts,
    )
