"""The scene from above, oriented as the robot's camera sees it: the robot's left hand on the
picture's left, the far edge of the table (where the human stands) at the top."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

from llmmap.render.draw import new_figure, save
from llmmap.render.layout import HAND_EDGE, HAND_FILL, JOINT_FILL
from llmmap.scene.camera import Camera
from llmmap.scene.model import Area, AreaLines, PointKind, Scene, SceneObject, ScenePoint
from llmmap.scene.recognizer import recognize

if TYPE_CHECKING:
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure
    from matplotlib.lines import Line2D
    from matplotlib.text import Annotation

# marker, size in points
OBJECT_MARKERS = {
    "block": ("s", 13.0),
    "cup": ("o", 13.0),
    "bowl": ("o", 26.0),
    "fruit": ("o", 9.0),
}
UNKNOWN_OBJECT_MARKER = ("D", 10.0)
POINT_MARKER = ("x", 9.0)
ORIGIN_MARKER = ("P", 12.0)
NO_COLOUR = "#bbbbbb"
LABEL_SIZE = 7.5
TEXT_COLOUR = "#222222"
LABEL_MARGIN_PT = 2.0  # clear space kept around a label


@dataclass(frozen=True)
class Mark:
    """Something drawn as a marker with a name next to it."""

    y: float
    x: float
    marker: str
    size: float
    face: str
    label: str
    edge_width: float = 1.0


def _object_mark(o: SceneObject, on_line: Area | None, lines: AreaLines) -> Mark:
    from matplotlib.colors import is_color_like

    marker, size = OBJECT_MARKERS.get(o.kind, UNKNOWN_OBJECT_MARKER)
    face = o.color if o.color and is_color_like(o.color) else NO_COLOUR
    label = f"{o.name} (water)" if o.has_water else o.name
    # On a line the picture cannot tell which area counts; the recognizer's answer can.
    if on_line is not None:
        label += f" [{on_line.value}]"
    # A detector may give only a box: drawn where the default camera sees its centre.
    at = o.position or Camera(lines=lines).seen_at(o.bbox)
    return Mark(at.y, at.x, marker, size, face, label)


def _point_mark(p: ScenePoint) -> Mark:
    y, x = p.position.y, p.position.x
    if p.kind == PointKind.HAND_ORIGIN:
        side = "left" if y > 0 else "right"
        return Mark(y, x, *ORIGIN_MARKER, HAND_EDGE[side], p.name)
    # "handover_1" or "store_point" already say what they are; "tray" does not need to.
    kind_word = p.kind.value.split("_")[-1]
    label = p.name if kind_word in p.name else f"{p.name} ({p.kind.value})"
    return Mark(y, x, *POINT_MARKER, TEXT_COLOUR, label, edge_width=2.0)


def _shade_areas(ax: Axes, scene: Scene) -> None:
    t, lines = scene.table, scene.lines
    bands = (
        ("LEFT area", lines.left_y, t.y_max, HAND_FILL["left"]),
        ("overlap", lines.right_y, lines.left_y, JOINT_FILL),
        ("RIGHT area", t.y_min, lines.right_y, HAND_FILL["right"]),
    )
    for name, lo, hi, fill in bands:
        ax.fill_between([lo, hi], t.x_min, t.x_max, color=fill, alpha=0.45, lw=0, zorder=0)
        ax.text(
            (lo + hi) / 2,
            t.x_max - 0.015,
            name,
            ha="center",
            va="top",
            fontsize=9,
            color="#444444",
            zorder=1,
        )
    for y in (lines.left_y, lines.right_y):
        ax.plot([y, y], [t.x_min, t.x_max], color="black", lw=2, zorder=1)
    ax.plot(
        [t.y_min, t.y_max, t.y_max, t.y_min, t.y_min],
        [t.x_min, t.x_min, t.x_max, t.x_max, t.x_min],
        color="#8a6d3b",
        lw=1.5,
        zorder=1,
    )


def _draw_human(ax: Axes, scene: Scene) -> None:
    from matplotlib.patches import Circle, Ellipse

    p = scene.human.position
    ax.add_patch(Ellipse((p.y, p.x), 0.16, 0.06, color="#7f8c8d", zorder=3))
    ax.add_patch(Circle((p.y, p.x), 0.028, color="#34495e", zorder=4))
    ax.text(p.y, p.x + 0.04, "human", ha="center", va="bottom", fontsize=9, zorder=4)


def _draw_robot(ax: Axes, scene: Scene) -> None:
    from matplotlib.patches import FancyBboxPatch

    x = scene.table.x_min - 0.09
    box = FancyBboxPatch(
        (-0.3, x - 0.03), 0.6, 0.06, boxstyle="round,pad=0.01", color="#95a5a6", zorder=2
    )
    ax.add_patch(box)
    ax.text(0, x, "robot", ha="center", va="center", fontsize=9, zorder=3)


def _draw_marks(ax: Axes, marks: list[Mark]) -> tuple[list[Line2D], list[Annotation]]:
    dots, labels = [], []
    for m in marks:
        (dot,) = ax.plot(
            m.y,
            m.x,
            marker=m.marker,
            markersize=m.size,
            markerfacecolor=m.face,
            markeredgecolor="black" if m.marker != "x" else m.face,
            markeredgewidth=m.edge_width,
            linestyle="none",
            zorder=5,
        )
        dots.append(dot)
        labels.append(
            ax.annotate(
                m.label,
                (m.y, m.x),
                xytext=(0, 0),
                textcoords="offset points",
                fontsize=LABEL_SIZE,
                color=TEXT_COLOUR,
                zorder=6,
                # Keeps a name readable where it lies across an area line.
                bbox={"boxstyle": "round,pad=0.1", "fc": "white", "alpha": 0.6, "lw": 0},
            )
        )
    return dots, labels


def _label_sides(gap: float) -> tuple[tuple[float, float, str, str], ...]:
    """Where a label may go, in order of preference: (dx, dy) in points, ha, va."""
    return (
        (0, -gap, "center", "top"),
        (0, gap, "center", "bottom"),
        (gap, 0, "left", "center"),
        (-gap, 0, "right", "center"),
        (gap, -gap, "left", "top"),
        (-gap, gap, "right", "bottom"),
    )


def _place_labels(
    fig: Figure, ax: Axes, marks: list[Mark], dots: list[Line2D], labels: list[Annotation]
) -> None:
    """Put each label on the first side of its marker where it overlaps nothing placed yet.

    Neighbours may be as close as 8 cm, less than a name is long, so labels all put below
    their markers would run into each other.
    """
    fig.canvas.draw()  # fixes the layout, so that extents are final
    renderer = fig.canvas.get_renderer()  # type: ignore[attr-defined]
    margin = LABEL_MARGIN_PT * fig.dpi / 72
    dot_boxes = [d.get_window_extent(renderer) for d in dots]
    taken = [t.get_window_extent(renderer) for t in ax.texts if t not in labels]
    for i, (m, label) in enumerate(zip(marks, labels, strict=True)):
        # Its own marker is kept clear by the offset; the margin would only make them touch.
        others = taken + dot_boxes[:i] + dot_boxes[i + 1 :]
        sides = _label_sides(m.size / 2 + 2)
        for dx, dy, ha, va in (*sides, sides[0]):  # crowded all round: below, after all
            label.xyann = (dx, dy)
            label.set_horizontalalignment(ha)
            label.set_verticalalignment(va)
            box = label.get_window_extent(renderer).padded(margin)
            if not any(box.overlaps(other) for other in others):
                break
        taken.append(label.get_window_extent(renderer))


def _legend(ax: Axes) -> None:
    from matplotlib.lines import Line2D

    def proxy(marker: str, size: float, label: str, face: str = "white") -> Line2D:
        edge = TEXT_COLOUR if marker == "x" else "black"
        return Line2D(
            [],
            [],
            marker=marker,
            markersize=min(size, 16) * 0.8,
            markerfacecolor=face,
            markeredgecolor=edge,
            markeredgewidth=1.5 if marker == "x" else 1,
            linestyle="none",
            label=label,
        )

    handles = [proxy(m, s, kind) for kind, (m, s) in OBJECT_MARKERS.items()]
    handles += [
        proxy(*POINT_MARKER, "point"),
        proxy(*ORIGIN_MARKER, "hand origin", face=HAND_EDGE["left"]),
    ]
    ax.legend(
        handles=handles,
        loc="upper left",
        bbox_to_anchor=(1.01, 1),
        fontsize=8,
        frameon=False,
        borderaxespad=0,
        labelspacing=1.0,
    )


def render_scene(scene: Scene, path: str | Path, title: str = "") -> Path:
    """Draw the table from above with areas, objects, points, the human and the robot."""
    t = scene.table
    fig = new_figure(10, 6)
    ax = fig.add_subplot()
    _shade_areas(ax, scene)
    _draw_robot(ax, scene)
    _draw_human(ax, scene)
    on_line = {r.name: r.area for r in recognize(scene).straddling}
    marks = [_object_mark(o, on_line.get(o.name), scene.lines) for o in scene.objects]
    marks += [_point_mark(p) for p in scene.points]
    dots, labels = _draw_marks(ax, marks)
    xs = [t.x_min - 0.14, t.x_max + 0.05, scene.human.position.x + 0.12]
    ax.set_ylim(min(xs), max(xs))
    ax.set_xlim(t.y_max + 0.05, t.y_min - 0.05)  # the robot's left (larger y) on the left
    ax.set_aspect("equal")
    ax.set_xlabel("y (m): robot's left ←   → robot's right")
    ax.set_ylabel("x (m): back, at the robot → front")
    _legend(ax)
    heading = f"{title}\n" if title else ""
    ax.set_title(
        f"{heading}table from above, as the robot's camera sees it; "
        "[area]: where the recognizer puts a box that crosses a line",
        fontsize=10,
    )
    _place_labels(fig, ax, marks, dots, labels)
    return save(fig, Path(path))
