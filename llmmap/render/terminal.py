"""The plan as a terminal table: one row per step, a column per hand in the cell's order (LEFT
and RIGHT on NICOL)."""

from __future__ import annotations

from rich.console import Console
from rich.table import Table

from llmmap.pddl.parser import parse_problem
from llmmap.pddl.writer import goal_to_pddl
from llmmap.pipeline import PlanningRun
from llmmap.plan.model import ParallelPlan, PlanAction
from llmmap.problem.goal import goal_in_words
from llmmap.render.layout import in_cell_order, lane_hands
from llmmap.scene.model import Scene
from llmmap.tasks.model import CUSTOM_FAMILY, Task


def _label(action: PlanAction) -> str:
    return f"{action.action}({', '.join(action.args)})"


def _joint_label(action: PlanAction, hands: tuple[str, ...]) -> str:
    """A joint skill, in each of its hands' columns: the columns say which hands, so its hand
    arguments are left out, and the hands named after it where the cell has more than two."""
    args = [a for a in action.args if a not in action.hands]
    named = [h for h in hands if h in action.hands]  # in the columns' order
    together = "both hands" if len(hands) == 2 else " + ".join(named)
    return f"[bold]{action.action}({', '.join(args)})[/bold] ({together})"


def steps_table(plan: ParallelPlan, spoken: dict[str, str] | None = None) -> Table:
    """One row per step, one column per hand; `spoken` puts how a person says a hand under its
    name in the header."""
    hands = lane_hands(plan)
    said = spoken or {}
    headers = [f"{h.upper()}\n{said[h]}" if said.get(h) else h.upper() for h in hands]
    table = Table("step", title=f"{plan.makespan} parallel steps")
    for header in headers:
        # Four or more hands share a terminal's width: a long name wraps rather than being cut.
        table.add_column(header, overflow="fold")
    for t, step in enumerate(plan.steps, start=1):
        cells = dict.fromkeys(hands, "")
        for action in step:
            label = _joint_label(action, hands) if len(action.hands) > 1 else _label(action)
            for hand in action.hands:
                cells[hand] = "\n".join(filter(None, (cells[hand], label)))
        table.add_row(str(t), *(cells[h] for h in hands))
    return table


def print_goal(console: Console, scene: Scene, problem_pddl: str) -> None:
    """The goal as the writer read it: in the scene's words, one line per condition, and PDDL."""
    goal = parse_problem(problem_pddl).goal
    console.print("goal as read:", highlight=False)
    for line in goal_in_words(scene, goal):
        console.print(f"  - {line}", highlight=False, markup=False)
    console.print(f"  {goal_to_pddl(goal)}", highlight=False, markup=False)


def print_run(
    console: Console,
    task: Task,
    run: PlanningRun,
    written: dict[str, str | None],
    title: str | None = None,
) -> None:
    stats = run.plan.stats
    console.print(title or f"[bold]{task.family}[/bold] seed {task.seed} — {task.variant}")
    if task.instruction:
        console.print(f"instruction: {task.instruction}", highlight=False, markup=False)
    if run.problem_pddl is not None:
        print_goal(console, task.scene, run.problem_pddl)
    cell = task.scene.robot_cell
    spoken = {h.name: h.label for h in cell.hands if h.label}
    console.print(steps_table(in_cell_order(run.plan, cell.hand_names), spoken))
    optimal = (
        "proven minimal" if stats.makespan_optimal else f"lower bound {stats.makespan_lower_bound}"
    )
    fewest = " (fewest at this makespan)" if stats.actions_minimal else ""
    console.print(
        f"makespan {run.plan.makespan} ({optimal}), {len(run.plan.actions)} actions{fewest}, "
        f"planner {stats.planner}, parallel steps {stats.parallel}"
    )
    console.print(
        f"time: problem writing {run.writer_s:.2f} s ({run.writer}), "
        f"planning {run.planner_s:.2f} s, total {run.total_s:.2f} s"
    )
    if run.report.success and task.family == CUSTOM_FAMILY:
        console.print("[green]executed against the scene: the goal as read holds[/green]")
    elif run.report.success:
        console.print("[green]executed against the true scene: the true goal holds[/green]")
    else:
        console.print(f"[red]execution failed: {run.report.failure}[/red]")
    for what, path in written.items():
        if path:
            console.print(f"wrote {what}: {path}")
