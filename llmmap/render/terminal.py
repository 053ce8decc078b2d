"""The plan as a terminal table: one row per step, a LEFT and a RIGHT column."""

from __future__ import annotations

from rich.console import Console
from rich.table import Table

from llmmap.pipeline import PlanningRun
from llmmap.plan.model import ParallelPlan, PlanAction
from llmmap.tasks.model import Task


def _label(action: PlanAction) -> str:
    return f"{action.action}({', '.join(action.args)})"


def steps_table(plan: ParallelPlan) -> Table:
    table = Table("step", "LEFT", "RIGHT", title=f"{plan.makespan} parallel steps")
    for t, step in enumerate(plan.steps, start=1):
        cells = {hand: "" for hand in plan.hands}
        for action in step:
            if len(action.hands) > 1:
                cells = {hand: f"[bold]{_label(action)}[/bold] (both hands)" for hand in plan.hands}
            for hand in action.hands:
                cells[hand] = cells[hand] or _label(action)
        table.add_row(str(t), *(cells[h] for h in plan.hands))
    return table


def print_run(
    console: Console, task: Task, run: PlanningRun, written: dict[str, str | None]
) -> None:
    stats = run.plan.stats
    console.print(f"[bold]{task.family}[/bold] seed {task.seed} — {task.variant}")
    console.print(f"instruction: {task.instruction}")
    console.print(steps_table(run.plan))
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
    if run.report.success:
        console.print("[green]executed against the true scene: the true goal holds[/green]")
    else:
        console.print(f"[red]execution failed: {run.report.failure}[/red]")
    for what, path in written.items():
        if path:
            console.print(f"wrote {what}: {path}")
