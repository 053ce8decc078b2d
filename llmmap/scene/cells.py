"""The robot cells that ship with llmmap: the paper's NICOL robot and two cells with more arms.

A cell is data (`Cell`); a shipped one also brings the table it is built around, so a
generator can lay out a task on it.  Geometry, in metres: the arms stand along the table's
near edge (x = 0.3) one beside the other along y, and every area a hand reaches lies within
about 0.7 m sideways of its base, inside a Franka Panda's reach (about 0.85 m).
"""

from __future__ import annotations

from pydantic import model_validator

from llmmap.errors import SceneError
from llmmap.scene.model import (
    Cell,
    CellArea,
    CellHand,
    CellLine,
    Frozen,
    Position,
    Table,
    nicol_cell,
)

MOUNT_X = 0.3
MOUNT_Z = 1.05


class ShippedCell(Frozen):
    """A named cell and the table it is built around."""

    name: str
    summary: str
    cell: Cell
    table: Table

    @model_validator(mode="after")
    def _fits(self) -> ShippedCell:
        self.cell.check_on(self.table)
        return self


def _hand(name: str, y: float, home: str, reaches: tuple[str, ...], label: str) -> CellHand:
    mount = Position(x=MOUNT_X, y=y, z=MOUNT_Z)
    return CellHand(name=name, mount=mount, home=home, reaches=reaches, label=label)


# Five areas from the robot's left to its right; both multi-arm cells cut the table this way.
_FIVE_AREAS = (
    CellArea(name="left_area", label="the left area"),
    CellArea(name="left_overlap_area", label="the left overlap area"),
    CellArea(name="middle_area", label="the middle area"),
    CellArea(name="right_overlap_area", label="the right overlap area"),
    CellArea(name="right_area", label="the right area"),
)
_FIVE_LINE_NAMES = ("left line", "left middle line", "right middle line", "right line")


def _five_lines(ys: tuple[float, ...], us: tuple[float, ...]) -> tuple[CellLine, ...]:
    return tuple(
        CellLine(name=n, y=y, u=u) for n, y, u in zip(_FIVE_LINE_NAMES, ys, us, strict=True)
    )


def dual_nicol_cell() -> Cell:
    """Two NICOL robots side by side along a long table: 4 hands, 5 areas.

    Each hand reaches two neighbouring areas, so an object carried from one end of the table
    to the other passes through three handovers (left1 -> right1 -> left2 -> right2)."""
    a = [area.name for area in _FIVE_AREAS]
    return Cell(
        name="dual-nicol",
        areas=_FIVE_AREAS,
        lines=_five_lines((0.8, 0.4, -0.4, -0.8), (200.0, 280.0, 360.0, 440.0)),
        hands=(
            _hand("left1", 0.9, a[0], (a[0], a[1]), "the left robot's left hand"),
            _hand("right1", 0.3, a[2], (a[1], a[2]), "the left robot's right hand"),
            _hand("left2", -0.3, a[2], (a[2], a[3]), "the right robot's left hand"),
            _hand("right2", -0.9, a[4], (a[3], a[4]), "the right robot's right hand"),
        ),
    )


def three_arm_cell() -> Cell:
    """Three arms in a row: the middle one reaches the middle and both overlaps next to it."""
    a = [area.name for area in _FIVE_AREAS]
    return Cell(
        name="three-arm",
        areas=_FIVE_AREAS,
        lines=_five_lines((0.45, 0.15, -0.15, -0.45), (240.0, 300.0, 340.0, 400.0)),
        hands=(
            _hand("left", 0.6, a[0], (a[0], a[1]), "the left arm"),
            _hand("middle", 0.0, a[2], (a[1], a[2], a[3]), "the middle arm"),
            _hand("right", -0.6, a[4], (a[3], a[4]), "the right arm"),
        ),
    )


SHIPPED_CELLS = (
    ShippedCell(
        name="nicol",
        summary="the paper's NICOL robot: 2 hands, 3 areas (the default)",
        cell=nicol_cell(),
        table=Table(),
    ),
    ShippedCell(
        name="dual-nicol",
        summary="two NICOL robots side by side along a long table: 4 hands, 5 areas",
        cell=dual_nicol_cell(),
        table=Table(y_min=-1.3, y_max=1.3),
    ),
    ShippedCell(
        name="three-arm",
        summary="three arms in a row: 3 hands, 5 areas",
        cell=three_arm_cell(),
        table=Table(y_min=-1.0, y_max=1.0),
    ),
)


DEFAULT_CELL = "nicol"


def shipped_cells() -> tuple[ShippedCell, ...]:
    return SHIPPED_CELLS


def cell_names() -> tuple[str, ...]:
    return tuple(c.name for c in SHIPPED_CELLS)


def shipped_cell(name: str) -> ShippedCell:
    """The shipped cell called `name`; SceneError naming the known ones otherwise."""
    for c in SHIPPED_CELLS:
        if c.name == name:
            return c
    raise SceneError(f"unknown cell {name!r}; the cells are {', '.join(cell_names())}")


cell_named = shipped_cell  # the name the shared design uses


def same_cell(given: Cell, shipped: ShippedCell) -> bool:
    """Whether a scene's cell is this shipped one: the same name, areas, hands and reach.

    Lines and mounts may differ: they are where a calibration put them."""
    def layout(cell: Cell) -> tuple:
        return cell.name, cell.area_names, tuple((h.name, h.reaches) for h in cell.hands)

    return layout(given) == layout(shipped.cell)


def check_cell(given: Cell, name: str, what: str) -> None:
    """Refuse `--cell NAME` when the input's own scene is on another cell, naming both."""
    shipped = shipped_cell(name)
    if same_cell(given, shipped):
        return
    if given.name == shipped.name:
        raise SceneError(
            f"{what} has a cell called {given.name!r} whose areas, hands or reach differ from "
            f"the shipped {shipped.name!r} (--cell); drop --cell to plan on the scene's own cell"
        )
    raise SceneError(
        f"{what} is on cell {given.name!r}, not {shipped.name!r} (--cell); drop --cell, or "
        f"generate the task on {shipped.name!r} with --task FAMILY --cell {shipped.name}"
    )


def _g(value: float) -> str:
    return f"{value:g}"


def area_spans(cell: Cell, table: Table) -> tuple[tuple[str, float, float], ...]:
    """Each area with the y range it covers on the table, from the robot's left to its right."""
    cuts = [table.y_max, *(line.y for line in cell.lines), table.y_min]
    return tuple((a, cuts[i], cuts[i + 1]) for i, a in enumerate(cell.area_names))


def cell_text(shipped: ShippedCell) -> str:
    """A shipped cell in plain text: its table, its areas left to right, and a grid of which
    hand reaches which area (x), the home area marked H."""
    cell, table = shipped.cell, shipped.table
    lines = [
        f"{shipped.name}: {shipped.summary}",
        f"  table: x {_g(table.x_min)}..{_g(table.x_max)}, y {_g(table.y_max)}..{_g(table.y_min)}"
        " (robot's left to right)",
        "  areas, left to right: "
        + ", ".join(f"{a} (y {_g(hi)}..{_g(lo)})" for a, hi, lo in area_spans(cell, table)),
        "  lines: "
        + ", ".join(f"{line.name} at y {_g(line.y)} (u {_g(line.u)})" for line in cell.lines),
    ]
    width = max(len(h.name) for h in cell.hands) + 2
    columns = [max(len(a), 3) + 2 for a in cell.area_names]
    areas = tuple(zip(cell.area_names, columns, strict=True))
    header = " " * width + "".join(a.ljust(w) for a, w in areas) + "mount, said as"
    lines.append("  reach (H: home area):")
    lines.append("    " + header)
    for hand in cell.hands:
        marks = [
            ("H" if a == hand.home else "x" if a in hand.reaches else ".").ljust(w)
            for a, w in areas
        ]
        mount = f"y {_g(hand.mount.y)}, {hand.spoken}"
        lines.append("    " + hand.name.ljust(width) + "".join(marks) + mount)
    return "\n".join(lines)
