"""The whole job in one call: scene and instruction → problem → parallel plan → verdict."""

from __future__ import annotations

import time

from llmmap.domain import bimanual_domain
from llmmap.execute.executor import ExecutionReport
from llmmap.execute.ground_truth import validate
from llmmap.pddl.check import check_problem
from llmmap.pddl.writer import problem_to_pddl
from llmmap.plan.model import ParallelPlan
from llmmap.plan.planners import DEFAULT_TIMEOUT_S, get_planner
from llmmap.problem.writer import get_writer
from llmmap.scene.model import Frozen
from llmmap.tasks.model import Task

DEFAULT_PLANNER = "optimal"


class PlanningRun(Frozen):
    """What one run produced: the written problem, the plan, the executor's verdict, timings."""

    family: str
    seed: int
    writer: str
    problem_pddl: str
    plan: ParallelPlan
    report: ExecutionReport
    writer_s: float
    planner_s: float
    total_s: float


def problem_name(task: Task) -> str:
    return f"{task.family.replace('-', '_')}_seed{task.seed}"


def plan_task(
    task: Task,
    writer: str = "builtin",
    planner: str = DEFAULT_PLANNER,
    timeout: float = DEFAULT_TIMEOUT_S,
) -> PlanningRun:
    """Write the problem for the task, plan it, and execute the plan against the true task."""
    start = time.perf_counter()
    domain = bimanual_domain()
    problem = get_writer(writer).write(task.scene, task.instruction, problem_name(task))
    check_problem(domain, problem)
    written = time.perf_counter()
    plan = get_planner(planner).solve(domain, problem, timeout)
    total = time.perf_counter() - start
    plan = plan.model_copy(update={"stats": plan.stats.model_copy(update={"total_s": total})})
    return PlanningRun(
        family=task.family,
        seed=task.seed,
        writer=writer,
        problem_pddl=problem_to_pddl(problem),
        plan=plan,
        report=validate(task, plan),
        writer_s=written - start,
        planner_s=plan.stats.planner_s,
        total_s=total,
    )
