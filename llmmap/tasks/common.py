"""What the task generators share: the table layout, fixed points, placement and variants."""

from __future__ import annotations

import math
import random
from collections.abc import Sequence
from typing import TypeVar

from llmmap.scene.camera import bbox_for, camera_around_y
from llmmap.scene.cells import DEFAULT_CELL, ShippedCell, shipped_cell
from llmmap.scene.fixed_points import HANDOVER_POSITIONS, hand_origins, handover_points
from llmmap.scene.model import (
    Area,
    AreaLines,
    BoundingBox,
    Cell,
    Frozen,
    Human,
    PointKind,
    Position,
    SceneObject,
    ScenePoint,
    Table,
)

__all__ = ["HANDOVER_POSITIONS", "hand_origins", "handover_points"]  # and the rest below

T = TypeVar("T")

TABLE = Table()
LINES = AreaLines()
TABLE_Z = TABLE.height
MIN_GAP = 0.08  # centre to centre, so detector boxes of neighbours rarely merge
LINE_MARGIN = 0.004  # keeps a centre off a line, where position and box could disagree
NEAR_LINE_CHANCE = 0.2  # how often an object is put astride a line on purpose
OBJECT_X = (0.40, 0.72)  # clear of the hand origins behind and the tray/serve point in front
FRONT_X = 0.85  # the tray and the serve point, just in front of the human
HUMAN_X = 1.25
HUMAN_WORDS = ("human", "person", "user")


def pick_variant(variants: Sequence[T], seed: int) -> T:
    """Return the seed's variant: consecutive blocks of len(variants) seeds cover them all."""
    n = len(variants)
    order = list(variants)
    random.Random(seed // n).shuffle(order)
    return order[seed % n]


HANDOVER_X = 0.56
HANDOVER_DY = 0.07  # the two handover points of a shared area, either side of its centre
HUMAN_SPAN = 0.15  # the person stands within this share of an area's width of its centre


class CellGeometry(Frozen):
    """Where a generator may put things on a shipped cell's table: each area's y range from
    the cell's lines and the table's edges, where the person may stand in front of each area,
    and the camera that draws the detector boxes."""

    shipped: ShippedCell
    human_y: dict[str, tuple[float, float]]  # area name -> y range of the person

    @classmethod
    def of(cls, name: str) -> CellGeometry:
        """The geometry of a shipped cell; NICOL keeps the paper generators' exact ranges."""
        if name == DEFAULT_CELL:
            return NICOL
        shipped = shipped_cell(name)
        return cls(shipped=shipped, human_y=_human_ranges(shipped.cell, shipped.table))

    @property
    def cell(self) -> Cell:
        return self.shipped.cell

    @property
    def table(self) -> Table:
        return self.shipped.table

    @property
    def is_default(self) -> bool:
        """NICOL scenes leave the cell and table out of their JSON, as they always did."""
        return self.shipped.name == DEFAULT_CELL

    def area_y(self, area: str) -> tuple[float, float]:
        """The y range of an area: from the line on its right up to the line on its left."""
        return _area_ranges(self.cell, self.table)[area]

    @property
    def lines_y(self) -> tuple[float, ...]:
        return tuple(line.y for line in self.cell.lines)

    def bbox(self, position: Position, size: float) -> BoundingBox:
        return bbox_for(position, size, camera_around_y(self.cell, position.y))

    @property
    def shared_areas(self) -> tuple[str, ...]:
        """The areas two or more hands reach, left to right: where things change hands."""
        return tuple(a for a in self.cell.area_names if len(self.cell.hands_reaching(a)) >= 2)

    def centre_y(self, area: str) -> float:
        lo, hi = self.area_y(area)
        return round((lo + hi) / 2, 3)

    def handover_positions(self) -> tuple[Position, ...]:
        return tuple(
            Position(x=HANDOVER_X, y=round(self.centre_y(a) + dy, 3))
            for a in self.shared_areas
            for dy in (HANDOVER_DY, -HANDOVER_DY)
        )

    def handover_points(self, releasable: bool) -> tuple[ScenePoint, ...]:
        """Two handover points in each shared area (NICOL: the paper's two in the overlap)."""
        areas = [a for a in self.shared_areas for _ in (1, 2)]
        places = zip(self.handover_positions(), map(self.where, areas), strict=True)
        return handover_points(releasable, list(places))

    def where(self, area: str) -> str:
        """How a person says where an area is: its label, or the middle of the table."""
        names = self.cell.area_names
        if len(names) % 2 == 1 and names.index(area) == len(names) // 2:
            return "the middle of the table"
        return self.cell.area(area).label

    def hand_origins(self) -> tuple[ScenePoint, ...]:
        return hand_origins(self.cell)

    def scene_fields(self) -> dict[str, object]:
        """The Scene fields that put a generated scene on this cell."""
        return {} if self.is_default else {"table": self.table, "cell": self.cell}


def _area_ranges(cell: Cell, table: Table) -> dict[str, tuple[float, float]]:
    cuts = [table.y_max, *(line.y for line in cell.lines), table.y_min]
    return {a: (cuts[i + 1], cuts[i]) for i, a in enumerate(cell.area_names)}


def _human_ranges(cell: Cell, table: Table) -> dict[str, tuple[float, float]]:
    ranges = {}
    for area, (lo, hi) in _area_ranges(cell, table).items():
        centre, half = (lo + hi) / 2, HUMAN_SPAN * (hi - lo)
        ranges[area] = (round(centre - half, 3), round(centre + half, 3))
    return ranges


NICOL = CellGeometry(
    shipped=shipped_cell(DEFAULT_CELL),
    human_y={
        Area.LEFT.pddl_name: (0.32, 0.5),
        Area.OVERLAP.pddl_name: (-0.08, 0.08),
        Area.RIGHT.pddl_name: (-0.5, -0.32),
    },
)


def area_name(area: Area | str) -> str:
    return area.pddl_name if isinstance(area, Area) else area


class Placer:
    """Random, non-overlapping positions on the table, each inside the area asked for."""

    def __init__(
        self,
        rng: random.Random,
        taken: Sequence[tuple[Position, float]] = (),
        geometry: CellGeometry = NICOL,
    ) -> None:
        self._rng = rng
        self._taken = list(taken)
        self._geometry = geometry

    def place(self, area: Area | str, size: float, z: float = TABLE_Z) -> Position:
        lo, hi = self._geometry.area_y(area_name(area))
        for _ in range(1000):
            # Millimetres are what a scene file needs, and keep it readable.
            x, y = self._rng.uniform(*OBJECT_X), self._y(size, lo, hi)
            pos = Position(x=round(x, 3), y=round(y, 3), z=z)
            if all(_gap(pos, p) >= max(MIN_GAP, (size + s) / 2) for p, s in self._taken):
                self._taken.append((pos, size))
                return pos
        raise RuntimeError(f"no free place left in {area_name(area)} for a {size} m object")

    def _y(self, size: float, lo: float, hi: float) -> float:
        table = self._geometry.table
        lo, hi = max(lo, table.y_min + size / 2), min(hi, table.y_max - size / 2)
        lines = [y for y in self._geometry.lines_y if lo <= y <= hi]
        if self._rng.random() < NEAR_LINE_CHANCE and size / 2 > 2 * LINE_MARGIN:
            # Closer to the line than half the object: its box will cross the line.
            line = self._rng.choice(lines)
            inward = 1.0 if line == lo else -1.0
            return line + inward * self._rng.uniform(LINE_MARGIN, size / 2 - LINE_MARGIN)
        return self._rng.uniform(lo + LINE_MARGIN, hi - LINE_MARGIN)


def _gap(a: Position, b: Position) -> float:
    return math.hypot(a.x - b.x, a.y - b.y)


def make_object(
    name: str,
    kind: str,
    position: Position,
    size: float,
    geometry: CellGeometry = NICOL,
    **kw: object,
) -> SceneObject:
    box = geometry.bbox(position, size)
    return SceneObject(name=name, kind=kind, position=position, bbox=box, **kw)


def fixed_spots(geometry: CellGeometry = NICOL) -> list[tuple[Position, float]]:
    """The table places taken before any object is put down."""
    return [(p, 0.06) for p in geometry.handover_positions()]


def human_in_front_of(
    rng: random.Random, area: Area | str, geometry: CellGeometry = NICOL
) -> Human:
    y = round(rng.uniform(*geometry.human_y[area_name(area)]), 3)
    return Human(position=Position(x=HUMAN_X, y=y, z=1.1))


def in_front_of_human(human: Human, z: float) -> Position:
    return Position(x=FRONT_X, y=human.position.y, z=z)


SERVE_Z = 1.0  # a served thing is held up in front of the human
TRAY_SIZE = 0.18


def serve_point(human: Human) -> ScenePoint:
    """Where things are held out to the human; nothing may be let go there."""
    return ScenePoint(
        name="serve_point",
        kind=PointKind.SERVE,
        label="the serve point in front of the human",
        position=in_front_of_human(human, SERVE_Z),
        releasable=False,
    )


def tray_before(human: Human, geometry: CellGeometry = NICOL) -> ScenePoint:
    at = in_front_of_human(human, TABLE_Z + 0.01)
    return ScenePoint(
        name="tray",
        kind=PointKind.TRAY,
        label="the tray in front of the human",
        position=at,
        bbox=geometry.bbox(at, TRAY_SIZE),
    )


def oxford_join(words: Sequence[str], last: str = "and") -> str:
    """Return 'a', 'a and b' or 'a, b and c', as people list things."""
    if len(words) <= 1:
        return "".join(words)
    return ", ".join(words[:-1]) + f" {last} " + words[-1]
