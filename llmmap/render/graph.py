"""The partial-order plan as a graph: DOT text for Graphviz, and the same graph drawn without it.

Nodes are actions coloured by hand, edges the plan's `order`; actions of one step share a
column (DOT `rank=same`), so boxes side by side in a column run in parallel.
"""

from __future__ import annotations

import shutil
import subprocess
from pathlib import Path
from typing import TYPE_CHECKING

from llmmap.plan.model import ParallelPlan
from llmmap.render.draw import (
    Rect,
    arrow,
    between_lanes,
    draw_boxes,
    label_fontsize,
    lane_axis,
    lane_y,
    new_figure,
    save,
)
from llmmap.render.layout import Box, colours, hand_colours, lane_hands, plan_boxes

if TYPE_CHECKING:
    from matplotlib.axes import Axes

DOT_TIMEOUT_S = 20.0
NODE_WIDTH = 0.7  # of a step; wide gaps leave room for the arrows
NODE_HEIGHT = 0.55  # of a lane
INCHES_PER_STEP = 1.6
SAME_HAND_EDGE = "#888888"
CROSS_HAND_EDGE = "#222222"


def _quote(text: str) -> str:
    return '"' + text.replace("\\", "\\\\").replace('"', '\\"').replace("\n", "\\n") + '"'


def _shares_hand(plan: ParallelPlan, a: int, b: int) -> bool:
    actions = plan.actions
    return bool(set(actions[a].hands) & set(actions[b].hands))


def plan_dot(plan: ParallelPlan) -> str:
    """Return the plan as a Graphviz digraph, steps left to right."""
    lines = [
        "digraph plan {",
        "  rankdir=LR;",
        '  node [shape=box, style="rounded,filled", fontname="Helvetica", fontsize=11];',
        '  edge [color="' + SAME_HAND_EDGE + '"];',
    ]
    for t, step in enumerate(plan.steps):
        first = sum(len(s) for s in plan.steps[:t])
        names = " ".join(f"a{first + i};" for i in range(len(step)))
        lines.append(f"  subgraph step_{t + 1} {{ rank=same; {names} }}")
    palette = hand_colours(lane_hands(plan))
    for n, t, action in plan.numbered():
        fill, edge = colours(action.hands, palette)
        label = f"{n}: {action.action}\n{' '.join(action.args)}\nstep {t + 1}"
        lines.append(f'  a{n} [label={_quote(label)}, fillcolor="{fill}", color="{edge}"];')
    for a, b in plan.order:
        extra = "" if _shares_hand(plan, a, b) else f' [color="{CROSS_HAND_EDGE}", penwidth=1.8]'
        lines.append(f"  a{a} -> a{b}{extra};")
    lines.append("}")
    return "\n".join(lines) + "\n"


def _draw_edge(ax: Axes, src: Box, dst: Box, rs: Rect, rd: Rect, n_lanes: int, colour: str) -> None:
    gid = f"a{src.index}-a{dst.index}"
    shared = set(src.lanes) & set(dst.lanes)
    if not shared:
        arrow(ax, *between_lanes(src, dst, rs, rd, inset=0.0), colour, gid)
        return
    lane = min(shared)
    y = lane_y(lane, n_lanes)
    if dst.step - src.step <= 1:
        arrow(ax, (rs.x1, y), (rd.x0, y), colour, gid)
        return
    # A same-lane edge that skips steps arcs around the boxes between, outside the lanes;
    # the bend shrinks with the span so every arc rises about as high and stays in the picture.
    over = lane == 0
    ys, yd = (rs.y1, rd.y1) if over else (rs.y0, rd.y0)
    rad = 0.45 / (dst.step - src.step)
    arrow(ax, (rs.xc, ys), (rd.xc, yd), colour, gid, rad=-rad if over else rad)


def render_graph_svg(
    plan: ParallelPlan, path: Path, title: str = "", spoken: dict[str, str] | None = None
) -> Path:
    """Draw the partial-order graph with a layered layout: x by step, y by hand lane."""
    boxes = plan_boxes(plan)
    hands = lane_hands(plan)
    n = len(hands)
    steps = max(plan.makespan, 1)
    fig = new_figure(1.2 + INCHES_PER_STEP * steps, 1.6 + 1.3 * n)
    ax = fig.add_subplot()
    fontsize = label_fontsize(boxes, INCHES_PER_STEP * NODE_WIDTH)
    rects = draw_boxes(ax, boxes, n, NODE_WIDTH, NODE_HEIGHT, fontsize, rounded=True)
    for a, b in plan.order:
        colour = SAME_HAND_EDGE if _shares_hand(plan, a, b) else CROSS_HAND_EDGE
        _draw_edge(ax, boxes[a], boxes[b], rects[a], rects[b], n, colour)
    lane_axis(ax, hands, plan.makespan, spoken)
    ax.set_ylim(-0.9, n - 0.1)  # room for the arcs of edges that skip steps
    ax.set_xlabel("step")
    heading = f"{title}\n" if title else ""
    ax.set_title(
        f"{heading}partial order: an arrow means 'must finish first' "
        "(dark: between hands); a column runs in parallel",
        fontsize=10,
        wrap=True,  # a short plan's picture is narrower than the title
    )
    return save(fig, path)


def render_dot_with_graphviz(dot_path: Path, svg_path: Path) -> Path | None:
    """Render the DOT file with Graphviz's `dot` if it is installed; None if not or if it fails."""
    exe = shutil.which("dot")
    if exe is None:
        return None
    try:
        subprocess.run(
            [exe, "-Tsvg", str(dot_path), "-o", str(svg_path)],
            check=True,
            capture_output=True,
            timeout=DOT_TIMEOUT_S,
        )
    except (subprocess.SubprocessError, OSError):
        return None
    return svg_path if svg_path.exists() and svg_path.stat().st_size else None
