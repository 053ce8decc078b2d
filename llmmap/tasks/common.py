"""What the task generators share: the table layout, fixed points, placement and variants."""

from __future__ import annotations

import math
import random
from collections.abc import Sequence
from typing import TypeVar

from llmmap.scene.camera import bbox_for
from llmmap.scene.fixed_points import HANDOVER_POSITIONS, hand_origins, handover_points
from llmmap.scene.model import (
    Area,
    AreaLines,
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
HUMAN_Y = {Area.LEFT: (0.32, 0.5), Area.OVERLAP: (-0.08, 0.08), Area.RIGHT: (-0.5, -0.32)}
AREA_Y = {
    Area.LEFT: (LINES.left_y, TABLE.y_max),
    Area.OVERLAP: (LINES.right_y, LINES.left_y),
    Area.RIGHT: (TABLE.y_min, LINES.right_y),
}
HUMAN_WORDS = ("human", "person", "user")


def pick_variant(variants: Sequence[T], seed: int) -> T:
    """Return the seed's variant: consecutive blocks of len(variants) seeds cover them all."""
    n = len(variants)
    order = list(variants)
    random.Random(seed // n).shuffle(order)
    return order[seed % n]


class Placer:
    """Random, non-overlapping positions on the table, each inside the area asked for."""

    def __init__(self, rng: random.Random, taken: Sequence[tuple[Position, float]] = ()) -> None:
        self._rng = rng
        self._taken = list(taken)

    def place(self, area: Area, size: float, z: float = TABLE_Z) -> Position:
        lo, hi = AREA_Y[area]
        for _ in range(1000):
            # Millimetres are what a scene file needs, and keep it readable.
            x, y = self._rng.uniform(*OBJECT_X), self._y(area, size, lo, hi)
            pos = Position(x=round(x, 3), y=round(y, 3), z=z)
            if all(_gap(pos, p) >= max(MIN_GAP, (size + s) / 2) for p, s in self._taken):
                self._taken.append((pos, size))
                return pos
        raise RuntimeError(f"no free place left in the {area.value} area for a {size} m object")

    def _y(self, area: Area, size: float, lo: float, hi: float) -> float:
        lo, hi = max(lo, TABLE.y_min + size / 2), min(hi, TABLE.y_max - size / 2)
        lines = [y for y in (LINES.left_y, LINES.right_y) if lo <= y <= hi]
        if self._rng.random() < NEAR_LINE_CHANCE and size / 2 > 2 * LINE_MARGIN:
            # Closer to the line than half the object: its box will cross the line.
            line = self._rng.choice(lines)
            inward = 1.0 if line == lo else -1.0
            return line + inward * self._rng.uniform(LINE_MARGIN, size / 2 - LINE_MARGIN)
        return self._rng.uniform(lo + LINE_MARGIN, hi - LINE_MARGIN)


def _gap(a: Position, b: Position) -> float:
    return math.hypot(a.x - b.x, a.y - b.y)


def make_object(name: str, kind: str, position: Position, size: float, **kw: object) -> SceneObject:
    return SceneObject(name=name, kind=kind, position=position, bbox=bbox_for(position, size), **kw)


def fixed_spots() -> list[tuple[Position, float]]:
    """The table places taken before any object is put down."""
    return [(p, 0.06) for p in HANDOVER_POSITIONS]


def human_in_front_of(rng: random.Random, area: Area) -> Human:
    return Human(position=Position(x=HUMAN_X, y=round(rng.uniform(*HUMAN_Y[area]), 3), z=1.1))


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


def tray_before(human: Human) -> ScenePoint:
    at = in_front_of_human(human, TABLE_Z + 0.01)
    return ScenePoint(
        name="tray",
        kind=PointKind.TRAY,
        label="the tray in front of the human",
        position=at,
        bbox=bbox_for(at, TRAY_SIZE),
    )


def oxford_join(words: Sequence[str], last: str = "and") -> str:
    """Return 'a', 'a and b' or 'a, b and c', as people list things."""
    if len(words) <= 1:
        return "".join(words)
    return ", ".join(words[:-1]) + f" {last} " + words[-1]
