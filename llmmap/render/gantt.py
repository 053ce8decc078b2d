"""The plan as a Gantt chart: a lane per hand over the steps, arrows where one hand waits on
another."""

from __future__ import annotations

from pathlib import Path

from llmmap.plan.model import ParallelPlan
from llmmap.render.draw import (
    arrow,
    between_lanes,
    draw_boxes,
    label_fontsize,
    lane_axis,
    new_figure,
    save,
)
from llmmap.render.layout import cross_hand_edges, lane_hands, plan_boxes

BOX_WIDTH = 0.88  # of a step
BOX_HEIGHT = 0.62  # of a lane; the rest is the gap the cross-hand arrows run in
INCHES_PER_STEP = 1.25


def plan_title(plan: ParallelPlan) -> str:
    joint = sum(len(a.hands) > 1 for a in plan.actions)
    two = "both hands" if len(lane_hands(plan)) == 2 else "two hands"
    both = f", {joint} with {two}" if joint else ""
    return f"makespan {plan.makespan} steps, {len(plan.actions)} actions{both}"


def render_gantt(
    plan: ParallelPlan, paths: list[Path], title: str = "", spoken: dict[str, str] | None = None
) -> list[Path]:
    """Draw the chart once and save it to each path; the suffix picks PNG or SVG.

    `spoken` gives how a person says a hand ("the left robot's left hand"), shown under the
    name of its lane."""
    boxes = plan_boxes(plan)
    hands = lane_hands(plan)
    n = len(hands)
    steps = max(plan.makespan, 1)
    fig = new_figure(1.2 + INCHES_PER_STEP * steps, 1.0 + 1.1 * n)
    ax = fig.add_subplot()
    fontsize = label_fontsize(boxes, INCHES_PER_STEP * BOX_WIDTH)
    rects = draw_boxes(ax, boxes, n, BOX_WIDTH, BOX_HEIGHT, fontsize)
    for a, b in cross_hand_edges(plan):
        start, end = between_lanes(boxes[a], boxes[b], rects[a], rects[b], inset=0.12)
        arrow(ax, start, end, "#333333", f"a{a}-a{b}", zorder=4)
    lane_axis(ax, hands, plan.makespan, spoken)
    ax.set_xlabel("step")
    heading = f"{title}\n" if title else ""
    other = "the other" if n == 2 else "another"
    ax.set_title(
        f"{heading}{plan_title(plan)}; arrows: one hand waits for {other}", fontsize=10, wrap=True
    )
    return [save(fig, p) for p in paths]
