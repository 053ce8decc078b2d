"""All the pictures of a planned task in one call: Gantt chart, partial-order graph, scene."""

from __future__ import annotations

from pathlib import Path

from llmmap.plan.model import ParallelPlan
from llmmap.render.gantt import render_gantt
from llmmap.render.graph import plan_dot, render_dot_with_graphviz, render_graph_svg
from llmmap.render.layout import in_cell_order
from llmmap.render.scene_view import render_scene
from llmmap.tasks.model import CUSTOM_FAMILY, Task

__all__ = ["render_plan_pictures", "render_scene"]


def render_plan_pictures(plan: ParallelPlan, task: Task, out_dir: str | Path) -> dict[str, Path]:
    """Write gantt.png, gantt.svg, plan.dot, plan.svg and scene.png into out_dir.

    Where Graphviz's `dot` is installed, plan.graphviz.svg is written as well.
    """
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    title = f"{task.family} seed {task.seed}"
    if task.family == CUSTOM_FAMILY:  # a user's scene: their words say what it is
        title = task.instruction[:80] or "your scene"
    cell = task.scene.robot_cell
    plan = in_cell_order(plan, cell.hand_names)
    # Lanes say how a person calls a hand where the cell says it ("the left robot's left hand").
    spoken = {h.name: h.label for h in cell.hands if h.label}
    png, svg = render_gantt(plan, [out / "gantt.png", out / "gantt.svg"], title, spoken)
    written = {"gantt.png": png, "gantt.svg": svg}
    dot = out / "plan.dot"
    dot.write_text(plan_dot(plan))
    written["plan.dot"] = dot
    written["plan.svg"] = render_graph_svg(plan, out / "plan.svg", title, spoken)
    written["scene.png"] = render_scene(task.scene, out / "scene.png", title)
    graphviz = render_dot_with_graphviz(dot, out / "plan.graphviz.svg")
    if graphviz is not None:
        written["plan.graphviz.svg"] = graphviz
    return written
