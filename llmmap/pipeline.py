"""The whole job in one call: scene and instruction → problem → parallel plan → verdict."""

from __future__ import annotations

import time
from dataclasses import dataclass

from llmmap.domain import bimanual_domain
from llmmap.execute.executor import ExecutionReport
from llmmap.execute.ground_truth import validate
from llmmap.llm.registry import LlmOptions, is_builtin, open_model
from llmmap.pddl.check import check_problem
from llmmap.pddl.model import Atom, Problem
from llmmap.pddl.writer import goal_to_pddl, problem_to_pddl
from llmmap.plan.model import ParallelPlan
from llmmap.plan.parallel import DEFAULT_MODE, ParallelMode, ParallelRule
from llmmap.plan.planners import DEFAULT_TIMEOUT_S, get_planner
from llmmap.problem.goal import check_instruction, read_goal
from llmmap.problem.llm_writer import LlmProblemWriter, WriterMode
from llmmap.problem.repair import DEFAULT_MAX_REPAIRS, Attempt, write_with_repairs
from llmmap.problem.writer import get_writer, scene_problem
from llmmap.scene.model import Frozen, Scene, SceneFile
from llmmap.tasks.model import CUSTOM_FAMILY, Task

DEFAULT_PLANNER = "optimal"
BUILTIN = "builtin"
GIVEN_GOAL = "goal"  # the writer's name when --goal gave the goal
SCENE_PROBLEM = "scene"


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
    goal_pddl: str | None = None  # the goal the plan was executed against


def problem_name(task: Task) -> str:
    return f"{task.family.replace('-', '_')}_seed{task.seed}"


def _finish(
    task: Task, plan: ParallelPlan, start: float, parallel: ParallelMode, **fields
) -> PlanningRun:
    total = time.perf_counter() - start
    stats = plan.stats.model_copy(update={"total_s": total})
    # The plan's hands are the cell's, in cell order, whichever planner (or model) wrote it.
    plan = plan.model_copy(update={"stats": stats, "hands": task.scene.robot_cell.hand_names})
    return PlanningRun(
        family=task.family,
        seed=task.seed,
        plan=plan,
        report=validate(task, plan, parallel),
        total_s=total,
        goal_pddl=task.goal_pddl,
        **fields,
    )


@dataclass(frozen=True)
class _Written:
    """A problem written and solved, before the plan is executed against any truth."""

    problem: Problem
    plan: ParallelPlan
    writer: str
    writer_s: float
    planner_s: float
    attempts: tuple[Attempt, ...] = ()


@dataclass(frozen=True)
class _Settings:
    """How a run writes and solves its problem: the arguments `plan_task` and `plan_scene`
    share."""

    llm: str
    planner: str
    timeout: float
    llm_options: LlmOptions | None
    llm_mode: WriterMode
    max_repairs: int
    parallel: ParallelMode


def _write_and_solve(
    scene: Scene,
    instruction: str,
    name: str,
    settings: _Settings,
    goal: tuple[Atom, ...] | None = None,
) -> _Written:
    start = time.perf_counter()
    domain = bimanual_domain()
    solver = get_planner(settings.planner)
    rule = ParallelRule.from_scene(scene, settings.parallel)
    timeout, llm = settings.timeout, settings.llm
    if goal is not None or is_builtin(llm):
        if goal is not None:
            problem, writer = scene_problem(scene, goal, name, GIVEN_GOAL), GIVEN_GOAL
        else:
            problem, writer = get_writer(BUILTIN).write(scene, instruction, name), BUILTIN
        check_problem(domain, problem)
        written = time.perf_counter()
        plan = solver.solve(domain, problem, timeout, rule)
        return _Written(
            problem=problem,
            plan=plan,
            writer=writer,
            writer_s=written - start,
            planner_s=plan.stats.planner_s,
        )
    with open_model(llm, settings.llm_options) as model:
        run = write_with_repairs(
            LlmProblemWriter(model, settings.llm_mode),
            scene,
            instruction,
            name,
            lambda problem: solver.solve(domain, problem, timeout, rule),
            settings.max_repairs,
        )
    return _Written(
        problem=run.problem,
        plan=run.plan,
        writer=llm,
        writer_s=run.llm_s,
        planner_s=run.planner_s,
        attempts=run.attempts,
    )


def _finish_written(
    task: Task, written: _Written, start: float, parallel: ParallelMode
) -> PlanningRun:
    return _finish(
        task,
        written.plan,
        start,
        parallel,
        writer=written.writer,
        problem_pddl=problem_to_pddl(written.problem),
        writer_s=written.writer_s,
        planner_s=written.planner_s,
        attempts=written.attempts,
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
    check_instruction(task.instruction)
    settings = _Settings(llm, planner, timeout, llm_options, llm_mode, max_repairs, parallel)
    written = _write_and_solve(task.scene, task.instruction, problem_name(task), settings)
    return _finish_written(task, written, start, parallel)


def plan_scene(
    scene: Scene,
    instruction: str = "",
    llm: str = BUILTIN,
    planner: str = DEFAULT_PLANNER,
    timeout: float = DEFAULT_TIMEOUT_S,
    llm_options: LlmOptions | None = None,
    llm_mode: WriterMode = WriterMode.PROBLEM,
    max_repairs: int = DEFAULT_MAX_REPAIRS,
    goal: str | None = None,
    name: str = SCENE_PROBLEM,
    parallel: ParallelMode = DEFAULT_MODE,
) -> PlanningRun:
    """Plan what the instruction asks in a scene of one's own; no answer key needed.

    The writer (built-in or `llm`) reads the goal from the instruction; `goal` (a PDDL
    conjunction) skips the writer.  The plan is executed against the scene and the goal as
    read (`run.goal_pddl`), under the step rule `parallel` as in `plan_task`."""
    start = time.perf_counter()
    given = read_goal(scene, goal) if goal is not None else None
    if given is None or instruction.strip():
        instruction = check_instruction(instruction)
    settings = _Settings(llm, planner, timeout, llm_options, llm_mode, max_repairs, parallel)
    written = _write_and_solve(scene, instruction, name, settings, given)
    task = custom_task(scene, instruction, written.problem.goal)
    return _finish_written(task, written, start, parallel)


def custom_task(scene: Scene, instruction: str, goal: tuple[Atom, ...]) -> Task:
    """A task whose answer key is the goal as read: what `validate` checks a plan against."""
    if isinstance(scene, SceneFile):
        scene = scene.scene()
    return Task(
        family=CUSTOM_FAMILY,
        scene=scene,
        instruction=instruction,
        goal_pddl=goal_to_pddl(goal),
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
