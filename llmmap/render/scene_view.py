"""The scene from above, oriented as the robot's camera sees it: the robot's left hand on the
picture's left, the far edge of the table (where the human stands) at the top.

The table, its areas and lines and the hands' mounts are the scene's own cell: an area is
shaded in the colour of the one hand that reaches it (the hands' colours of the Gantt chart),
or in the joint skills' purple where several hands reach it, and says which."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

from llmmap.render.draw import new_figure, save
from llmmap.render.layout import JOINT_FILL, OTHER_FILL, hand_colours
from llmmap.scene.camera import seen_in_cell
from llmmap.scene.model import (
    Cell,
    PointKind,
    Position,
    Scene,
    SceneObject,
    ScenePoint,
    Table,
    nicol_cell,
)
from llmmap.scene.recognizer import Recognition, recognize

if TYPE_CHECKING:
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure
    from matplotlib.lines import Line2D
    from matplotlib.text import Annotation, Text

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
MIN_CAPTION_PT = 5.0
AREA_ALPHA = 0.45
STRIPE_M = 0.04  # width of the stripes of an area some (not all) hands share
MOUNT_TOLERANCE_M = 0.01  # a hand origin this close to a mount stands for the mount
# The picture is drawn for NICOL's 1.6 m by 0.7 m table and grows with a larger one.
BASE_FIGURE_IN = (10.0, 6.0)
BASE_TABLE_M = (1.6, 0.7)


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


def _object_mark(o: SceneObject, on_line: Recognition | None, cell: Cell) -> Mark:
    from matplotlib.colors import is_color_like

    marker, size = OBJECT_MARKERS.get(o.kind, UNKNOWN_OBJECT_MARKER)
    face = o.color if o.color and is_color_like(o.color) else NO_COLOUR
    label = f"{o.name} (water)" if o.has_water else o.name
    # On a line the picture cannot tell which area counts; the recognizer's answer can.
    if on_line is not None:
        label += f" [{on_line.area.value if on_line.area else on_line.area_name}]"
    # A detector may give only a box: drawn where the default camera sees its centre.
    at = o.position or seen_in_cell(o.bbox, cell)
    return Mark(at.y, at.x, marker, size, face, label)


def _hand_of_origin(p: ScenePoint, cell: Cell) -> str:
    """The hand a resting point belongs to: by its name (`left_origin`), else the nearest mount."""
    for hand in cell.hands:
        if p.name == f"{hand.name}_origin":
            return hand.name
    nearest = min(
        cell.hands, key=lambda h: (h.mount.y - p.position.y) ** 2 + (h.mount.x - p.position.x) ** 2
    )
    return nearest.name


def _point_mark(p: ScenePoint, cell: Cell, edges: dict[str, str]) -> Mark:
    y, x = p.position.y, p.position.x
    if p.kind == PointKind.HAND_ORIGIN:
        return Mark(y, x, *ORIGIN_MARKER, edges[_hand_of_origin(p, cell)], p.name)
    # "handover_1" or "store_point" already say what they are; "tray" does not need to.
    kind_word = p.kind.value.split("_")[-1]
    label = p.name if kind_word in p.name else f"{p.name} ({p.kind.value})"
    return Mark(y, x, *POINT_MARKER, TEXT_COLOUR, label, edge_width=2.0)


def _mount_marks(scene: Scene, edges: dict[str, str]) -> list[Mark]:
    """A mark with the hand's name at each mount that no hand origin of the scene stands on."""
    origins = [p.position for p in scene.points_of(PointKind.HAND_ORIGIN)]

    def marked(at: Position) -> bool:
        return any(
            abs(o.x - at.x) <= MOUNT_TOLERANCE_M and abs(o.y - at.y) <= MOUNT_TOLERANCE_M
            for o in origins
        )

    return [
        Mark(h.mount.y, h.mount.x, *ORIGIN_MARKER, edges[h.name], h.name)
        for h in scene.robot_cell.hands
        if not marked(h.mount)
    ]


def area_caption(cell: Cell, area: str) -> str:
    """Which hands reach an area: 'LEFT area' for one, 'overlap' for all, else who meet there."""
    hands = [h.upper() for h in cell.hands_reaching(area)]
    if not hands:
        return "no hand"
    if len(hands) == 1:
        return f"{hands[0]} area"
    if len(hands) == len(cell.hands):
        return "overlap"
    return "overlap\n" + " + ".join(hands)


def area_fills(cell: Cell, area: str, fills: dict[str, str]) -> list[str]:
    """The colours an area is shaded in: its one hand's; the joint skills' purple where every
    hand of the cell reaches it; else stripes of the colours of the hands that meet there."""
    hands = cell.hands_reaching(area)
    if not hands:
        return [OTHER_FILL]
    if len(hands) == 1:
        return [fills[hands[0]]]
    if len(hands) == len(cell.hands):
        return [JOINT_FILL]
    return [fills[h] for h in hands]


def _shade_band(ax: Axes, lo: float, hi: float, t: Table, colours: list[str]) -> None:
    """Fill the band in one colour, or in diagonal stripes of several, one after the other."""
    from matplotlib.colors import to_rgb
    from matplotlib.patches import Polygon, Rectangle

    if len(colours) == 1:
        ax.fill_between(
            [lo, hi], t.x_min, t.x_max, color=colours[0], alpha=AREA_ALPHA, lw=0, zorder=0
        )
        return
    # Stripes are opaque, in the colour the single fills show over the white page, so that
    # they do not blend with the stripe under them.
    shades = [
        tuple(AREA_ALPHA * c + (1 - AREA_ALPHA) for c in to_rgb(colour)) for colour in colours
    ]
    ax.fill_between([lo, hi], t.x_min, t.x_max, color=shades[0], lw=0, zorder=0)
    clip = Rectangle((lo, t.x_min), hi - lo, t.x_max - t.x_min, transform=ax.transData)
    depth = t.x_max - t.x_min
    start = lo - depth
    for k in range(int((hi - start) / STRIPE_M) + 1):
        if k % len(shades) == 0:  # the base fill's own stripe
            continue
        shade = shades[k % len(shades)]
        y0 = start + k * STRIPE_M
        corners = [
            (y0, t.x_min),
            (y0 + STRIPE_M, t.x_min),
            (y0 + STRIPE_M + depth, t.x_max),
            (y0 + depth, t.x_max),
        ]
        stripe = Polygon(corners, closed=True, color=shade, lw=0, zorder=0)
        ax.add_patch(stripe)
        stripe.set_clip_path(clip)


def _area_bands(scene: Scene) -> list[tuple[str, float, float]]:
    """(area, low y, high y) of each area, cut to the table."""
    t, cell = scene.table, scene.robot_cell
    cuts = [t.y_max, *(line.y for line in cell.lines), t.y_min]
    bands = []
    for i, area in enumerate(cell.area_names):
        hi, lo = min(cuts[i], t.y_max), max(cuts[i + 1], t.y_min)
        if hi > lo:
            bands.append((area, lo, hi))
    return bands


def _shade_areas(ax: Axes, scene: Scene, fills: dict[str, str]) -> list[tuple[Text, float, float]]:
    """Shade and caption the areas, draw the lines and the table; return the captions with the
    band each must fit in."""
    t, cell = scene.table, scene.robot_cell
    captions = []
    # NICOL's areas need no PDDL names under the caption; another cell's plans name theirs.
    named = cell.area_names != nicol_cell().area_names
    for area, lo, hi in _area_bands(scene):
        _shade_band(ax, lo, hi, t, area_fills(cell, area, fills))
        caption = area_caption(cell, area)
        text = ax.text(
            (lo + hi) / 2,
            t.x_max - 0.015,
            caption,
            ha="center",
            va="top",
            fontsize=9,
            color="#444444",
            zorder=1,
        )
        text.set_gid(f"area-{area}")
        captions.append((text, lo, hi))
        if named:  # the PDDL name, in small type under the caption, wherever it ends
            ax.annotate(
                area,
                (0.5, 0.0),
                xycoords=text,
                xytext=(0, -1),
                textcoords="offset points",
                ha="center",
                va="top",
                fontsize=7,
                color="#555555",
                zorder=1,
            )
    for line in cell.lines:
        if t.y_min < line.y < t.y_max:
            ax.plot([line.y, line.y], [t.x_min, t.x_max], color="black", lw=2, zorder=1)
    ax.plot(
        [t.y_min, t.y_max, t.y_max, t.y_min, t.y_min],
        [t.x_min, t.x_min, t.x_max, t.x_max, t.x_min],
        color="#8a6d3b",
        lw=1.5,
        zorder=1,
    )
    return captions


def _fit_captions(fig: Figure, ax: Axes, captions: list[tuple[Text, float, float]]) -> None:
    """Keep each caption inside its area: hands on lines of their own, then smaller type."""
    fig.canvas.draw()  # fixes the layout, so that extents are final
    renderer = fig.canvas.get_renderer()  # type: ignore[attr-defined]
    for text, lo, hi in captions:
        (left, _), (right, _) = ax.transData.transform([(lo, 0), (hi, 0)])
        room = 0.95 * abs(right - left)
        if text.get_window_extent(renderer).width <= room:
            continue
        text.set_text(text.get_text().replace(" + ", " +\n"))
        size = text.get_fontsize()
        while text.get_window_extent(renderer).width > room and size > MIN_CAPTION_PT:
            size -= 0.5
            text.set_fontsize(size)


def _draw_human(ax: Axes, scene: Scene) -> None:
    from matplotlib.patches import Circle, Ellipse

    p = scene.human.position
    ax.add_patch(Ellipse((p.y, p.x), 0.16, 0.06, color="#7f8c8d", zorder=3))
    ax.add_patch(Circle((p.y, p.x), 0.028, color="#34495e", zorder=4))
    ax.text(p.y, p.x + 0.04, "human", ha="center", va="bottom", fontsize=9, zorder=4)


def _draw_robot(ax: Axes, scene: Scene) -> None:
    """The robot's body behind the table: between its outer mounts (0.15 m in), 0.6 m at least."""
    from matplotlib.patches import FancyBboxPatch

    cell = scene.robot_cell
    x = scene.table.x_min - 0.09
    ys = [h.mount.y for h in cell.hands]
    lo, hi = min(ys) + 0.15, max(ys) - 0.15
    if hi - lo < 0.6:
        lo, hi = (lo + hi) / 2 - 0.3, (lo + hi) / 2 + 0.3
    box = FancyBboxPatch(
        (lo, x - 0.03), hi - lo, 0.06, boxstyle="round,pad=0.01", color="#95a5a6", zorder=2
    )
    ax.add_patch(box)
    name = "robot" if cell.name == "nicol" else f"robot cell {cell.name}"
    ax.text((lo + hi) / 2, x, name, ha="center", va="center", fontsize=9, zorder=3)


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


def _legend(ax: Axes, cell: Cell, edges: dict[str, str]) -> None:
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
    handles.append(proxy(*POINT_MARKER, "point"))
    # Where the cell says how a person calls a hand, the legend pairs its colour and both names.
    if any(h.label for h in cell.hands):
        handles += [
            proxy(*ORIGIN_MARKER, f"{h.name}: {h.spoken}", face=edges[h.name]) for h in cell.hands
        ]
    else:
        handles.append(proxy(*ORIGIN_MARKER, "hand origin", face=edges[cell.hand_names[0]]))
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
    """Draw the table from above with the cell's areas, objects, points, the human and the
    robot's hands."""
    t, cell = scene.table, scene.robot_cell
    colours = hand_colours(cell.hand_names)
    fills = {h: fill for h, (fill, _) in colours.items()}
    edges = {h: edge for h, (_, edge) in colours.items()}
    grow_w = max(1.0, (t.y_max - t.y_min) / BASE_TABLE_M[0])
    grow_h = max(1.0, (t.x_max - t.x_min) / BASE_TABLE_M[1])
    fig = new_figure(BASE_FIGURE_IN[0] * grow_w, BASE_FIGURE_IN[1] * grow_h)
    ax = fig.add_subplot()
    captions = _shade_areas(ax, scene, fills)
    _draw_robot(ax, scene)
    _draw_human(ax, scene)
    on_line = {r.name: r for r in recognize(scene).straddling}
    marks = [_object_mark(o, on_line.get(o.name), cell) for o in scene.objects]
    marks += [_point_mark(p, cell, edges) for p in scene.points]
    marks += _mount_marks(scene, edges)
    dots, labels = _draw_marks(ax, marks)
    xs = [t.x_min - 0.14, t.x_max + 0.05, scene.human.position.x + 0.12]
    ax.set_ylim(min(xs), max(xs))
    ax.set_xlim(t.y_max + 0.05, t.y_min - 0.05)  # the robot's left (larger y) on the left
    ax.set_aspect("equal")
    ax.set_xlabel("y (m): robot's left ←   → robot's right")
    ax.set_ylabel("x (m): back, at the robot → front")
    _legend(ax, cell, edges)
    heading = f"{title}\n" if title else ""
    ax.set_title(
        f"{heading}table from above, as the robot's camera sees it; "
        "[area]: where the recognizer puts a box that crosses a line",
        fontsize=10,
    )
    _fit_captions(fig, ax, captions)
    _place_labels(fig, ax, marks, dots, labels)
    return save(fig, Path(path))
