"""Matplotlib pieces the plan pictures share: a headless figure, saving, boxes in lanes.

matplotlib is imported inside the functions so that `import llmmap` stays fast; figures are
made without pyplot, so no GUI backend is ever chosen and no global figure state is kept.
"""

from __future__ import annotations

import textwrap
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

from llmmap.render.layout import Box

if TYPE_CHECKING:
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure


DPI = 150


@dataclass(frozen=True)
class Rect:
    x0: float
    y0: float
    x1: float
    y1: float

    @property
    def xc(self) -> float:
        return (self.x0 + self.x1) / 2

    @property
    def yc(self) -> float:
        return (self.y0 + self.y1) / 2


def new_figure(width: float, height: float) -> Figure:
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    # Drawn at the resolution it is saved at, so text measured before saving keeps its size.
    fig = Figure(figsize=(width, height), dpi=DPI, layout="constrained")
    FigureCanvasAgg(fig)  # a renderer to measure text with, without choosing a GUI backend
    return fig


def save(fig: Figure, path: Path) -> Path:
    from matplotlib import rc_context

    path.parent.mkdir(parents=True, exist_ok=True)
    # Text stays text in SVG, so labels can be searched for and read by a screen reader.
    with rc_context({"svg.fonttype": "none"}):
        fig.savefig(path, dpi=DPI)
    return path


def lane_y(lane: int, n_lanes: int) -> float:
    """Lane 0 (the first hand, LEFT) is drawn on top."""
    return float(n_lanes - 1 - lane)


def _lanes_rect(
    step: int, top: int, bottom: int, n_lanes: int, width: float, height: float
) -> Rect:
    return Rect(
        x0=step + (1 - width) / 2,
        x1=step + (1 + width) / 2,
        y0=lane_y(bottom, n_lanes) - height / 2,
        y1=lane_y(top, n_lanes) + height / 2,
    )


def box_rect(box: Box, n_lanes: int, width: float, height: float) -> Rect:
    """The box's rectangle in data units: one unit per step along x, one per lane along y,
    from its top lane to its bottom one."""
    return _lanes_rect(box.step, box.top, box.bottom, n_lanes, width, height)


def segment_rects(box: Box, n_lanes: int, width: float, height: float) -> list[Rect]:
    """The rectangles drawn for the box: one per run of neighbouring lanes it covers."""
    return [_lanes_rect(box.step, t, b, n_lanes, width, height) for t, b in box.segments]


def label_fontsize(boxes: list[Box], box_width_in: float, largest: float = 9.0) -> float:
    """The largest font, up to `largest` points, at which every box's longest line fits."""
    longest = max((len(line) for b in boxes for line in b.label.splitlines()), default=1)
    # DejaVu Sans averages about 0.6 em a character; keep a little margin inside the box.
    fitting = 0.85 * box_width_in * 72 / (0.6 * longest)
    return max(5.0, min(largest, fitting))


def draw_boxes(
    ax: Axes,
    boxes: list[Box],
    n_lanes: int,
    width: float,
    height: float,
    fontsize: float,
    rounded: bool = False,
) -> dict[int, Rect]:
    """Draw every box with its label; return each action's rectangle by its number.

    A joint skill whose hands' lanes are not neighbours is drawn as a box in each run of its
    lanes, joined by a dashed line behind the lanes between them."""
    from matplotlib.patches import FancyBboxPatch

    rects = {}
    style = "round,pad=0,rounding_size=0.08" if rounded else "square,pad=0"
    for b in boxes:
        rects[b.index] = box_rect(b, n_lanes, width, height)
        parts = segment_rects(b, n_lanes, width, height)
        for k, r in enumerate(parts):
            # Ids as in plan.dot, so an SVG's box and label can be found per action.
            suffix = "" if k == 0 else f"-{k + 1}"
            patch = FancyBboxPatch(
                (r.x0, r.y0),
                r.x1 - r.x0,
                r.y1 - r.y0,
                boxstyle=style,
                facecolor=b.fill,
                edgecolor=b.edge,
                linewidth=1.2,
                zorder=2,
            )
            patch.set_gid(f"a{b.index}{suffix}")
            ax.add_patch(patch)
            text = ax.text(
                r.xc,
                r.yc,
                b.label,
                ha="center",
                va="center",
                fontsize=fontsize,
                zorder=3,
                linespacing=1.15,
            )
            text.set_gid(f"a{b.index}-label{suffix}")
        for upper, lower in zip(parts, parts[1:], strict=False):
            (joined,) = ax.plot(
                [upper.xc, lower.xc], [upper.y0, lower.y1], color=b.edge, lw=2, ls="--", zorder=1
            )
            joined.set_gid(f"a{b.index}-joined")
    return rects


def arrow(
    ax: Axes,
    start: tuple[float, float],
    end: tuple[float, float],
    colour: str,
    gid: str,
    rad: float = 0.0,
    zorder: float = 1,
) -> None:
    """Draw an arrow from start to end, bent by rad, with an id to find it by in an SVG."""
    drawn = ax.annotate(
        "",
        xy=end,
        xytext=start,
        arrowprops={
            "arrowstyle": "-|>",
            "color": colour,
            "lw": 1.3,
            "shrinkA": 0,
            "shrinkB": 0,
            "mutation_scale": 12,
            "connectionstyle": f"arc3,rad={rad}",
        },
        zorder=zorder,
    )
    drawn.arrow_patch.set_gid(gid)


def between_lanes(
    src: Box, dst: Box, rs: Rect, rd: Rect, inset: float
) -> tuple[tuple[float, float], tuple[float, float]]:
    """Return the ends of an arrow between boxes in different lanes.

    It leaves the side of the source facing the other lane and arrives on the facing side of
    the target, so it runs in the gap between the lanes instead of across other boxes.
    """
    downwards = src.top < dst.top
    start = (rs.x1 - inset, rs.y0 if downwards else rs.y1)
    end = (rd.x0 + inset, rd.y1 if downwards else rd.y0)
    return start, end


def lane_name(hand: str, spoken: str = "") -> str:
    """A lane's name: the hand's in capitals, and under it how a person says it, if given."""
    if not spoken:
        return hand.upper()
    return f"{hand.upper()}\n" + textwrap.fill(spoken, width=18)


def lane_axis(
    ax: Axes, hands: tuple[str, ...], makespan: int, spoken: dict[str, str] | None = None
) -> None:
    """Name the lanes on the y axis and number the steps from 1 on the x axis."""
    n = len(hands)
    said = spoken or {}
    ax.set_yticks([lane_y(i, n) for i in range(n)], [lane_name(h, said.get(h, "")) for h in hands])
    ax.set_xticks([t + 0.5 for t in range(makespan)], [str(t + 1) for t in range(makespan)])
    ax.set_xlim(0, max(makespan, 1))
    ax.set_ylim(-0.6, n - 0.4)
    ax.tick_params(length=0)
    for side in ("top", "right", "left"):
        ax.spines[side].set_visible(False)
