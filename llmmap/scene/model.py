"""The table scene as perception reports it: objects, named points, the human, the robot cell.

Coordinates follow the robot's frame, in metres: x from back to front, y from the
robot's right to its left, z up.  The camera looks along +x, so the robot's left
(larger y) is on the image's left (smaller u).

The robot cell (its hands, where they are mounted, the areas the table is cut into and which
hands reach which area) is data of the scene (`Scene.cell`); a scene without one has the
NICOL cell of the paper: two hands and three areas cut by the two lines of `Scene.lines`.
"""

from __future__ import annotations

import math
from enum import StrEnum
from functools import cache
from typing import Annotated, Any, ClassVar, Literal

from pydantic import (
    AfterValidator,
    BaseModel,
    ConfigDict,
    Field,
    SerializerFunctionWrapHandler,
    model_serializer,
    model_validator,
)

SCENE_FORMAT = "llmmap.scene/1"
# What a scene's objects may be; the kind says how a thing is drawn and read, the
# affordance flags say what the robot may do with it.  Add a kind here to use it.
OBJECT_KINDS = ("block", "cup", "bowl", "fruit", "plate", "box", "bottle")
# Names PDDL or the domain already uses: a scene object with one of them would be ambiguous.
RESERVED_NAMES = frozenset({"hand", "area", "point", "object", "either"})
_NAME_CHARS = frozenset("abcdefghijklmnopqrstuvwxyz0123456789_")


class Area(StrEnum):
    LEFT = "left"
    OVERLAP = "overlap"
    RIGHT = "right"

    @property
    def pddl_name(self) -> str:
        return f"{self.value}_area"

    @classmethod
    def from_pddl(cls, name: str) -> Area | None:
        """Return the NICOL area of this PDDL name, or None for an area of another cell."""
        for area in cls:
            if area.pddl_name == name:
                return area
        return None


def spot_name(object_name: str) -> str:
    """Return the point where an object lies at the start: every object is always at some point."""
    return f"{object_name}_spot"


class Frozen(BaseModel):
    model_config = ConfigDict(frozen=True, extra="forbid")


class _OmitsUnset(Frozen):
    """A model whose optional fields listed in `_omitted_when_none` are left out of its JSON
    when None, so that files written before those fields existed are written the same."""

    _omitted_when_none: ClassVar[tuple[str, ...]] = ()

    @model_serializer(mode="wrap")
    def _omit_none(self, handler: SerializerFunctionWrapHandler) -> dict[str, Any]:
        data = handler(self)
        for name in self._omitted_when_none:
            if data.get(name, 0) is None:
                del data[name]
        return data


def _pddl_name(value: str) -> str:
    if not value or value[0] not in "abcdefghijklmnopqrstuvwxyz" or set(value) - _NAME_CHARS:
        raise ValueError(
            f"name {value!r} must be lowercase ASCII letters, digits and _, starting with a "
            "letter (it becomes a PDDL name); put any other spelling in a label"
        )
    if value in RESERVED_NAMES:
        raise ValueError(f"name {value!r} is a word of PDDL or of the domain; choose another")
    return value


PddlName = Annotated[str, AfterValidator(_pddl_name)]
Finite = Annotated[float, Field(allow_inf_nan=False)]


class Position(Frozen):
    x: Finite
    y: Finite
    z: Finite = 0.83


class BoundingBox(Frozen):
    """A detector box in image pixels: u grows to the right, v grows downwards."""

    u_min: Finite
    v_min: Finite
    u_max: Finite
    v_max: Finite

    @model_validator(mode="after")
    def _ordered(self) -> BoundingBox:
        if self.u_min > self.u_max or self.v_min > self.v_max:
            raise ValueError(
                "bounding box needs u_min <= u_max and v_min <= v_max, got "
                f"u {self.u_min:g}..{self.u_max:g}, v {self.v_min:g}..{self.v_max:g}"
            )
        return self

    @property
    def u_centre(self) -> float:
        return (self.u_min + self.u_max) / 2

    @property
    def v_centre(self) -> float:
        return (self.v_min + self.v_max) / 2


class AreaLines(Frozen):
    """Where the two black lines that bound the overlap area are.

    On the table: the left line at y = left_y, the right line at y = right_y.
    In the camera image: the same lines at pixel columns left_u < right_u.
    """

    left_y: Finite = 0.2
    right_y: Finite = -0.2
    left_u: Finite = 280.0
    right_u: Finite = 360.0

    @model_validator(mode="after")
    def _ordered(self) -> AreaLines:
        if self.right_y >= self.left_y:
            raise ValueError("area lines need right_y < left_y")
        if self.left_u >= self.right_u:
            raise ValueError("area lines need left_u < right_u in the image")
        return self


class Table(Frozen):
    x_min: Finite = 0.3
    x_max: Finite = 1.0
    y_min: Finite = -0.8
    y_max: Finite = 0.8
    height: Finite = 0.83

    @model_validator(mode="after")
    def _ordered(self) -> Table:
        if self.x_min >= self.x_max or self.y_min >= self.y_max:
            raise ValueError("the table needs x_min < x_max and y_min < y_max")
        return self

    def holds(self, position: Position) -> bool:
        return self.x_min <= position.x <= self.x_max and self.y_min <= position.y <= self.y_max


# --- the robot cell -------------------------------------------------------------------


class CellArea(Frozen):
    """A strip of the table between two cut lines (or a line and the table's edge)."""

    name: PddlName  # the PDDL name: left_area
    label: str  # how a person says it: "the left area"


class CellLine(Frozen):
    """A line that cuts the table: at y on the table, at column u in the camera image."""

    name: str  # "left line"
    y: Finite
    u: Finite


class CellHand(Frozen):
    """An arm: where it is mounted, the area it rests over, and the areas it reaches."""

    name: PddlName
    mount: Position
    home: str  # the area the arm is mounted over (the domain's arm_at)
    reaches: tuple[str, ...]
    label: str = ""  # how a person says it: "the left robot's right hand"; "" for "the NAME hand"

    @property
    def spoken(self) -> str:
        return self.label or f"the {self.name} hand"

    @model_validator(mode="after")
    def _home_reached(self) -> CellHand:
        if not self.reaches:
            raise ValueError(
                f"hand {self.name!r} reaches no area; list in reaches the areas it can work in"
            )
        if self.home not in self.reaches:
            raise ValueError(f"hand {self.name!r}: its home area {self.home!r} is not in reaches")
        if len(set(self.reaches)) != len(self.reaches):
            raise ValueError(f"hand {self.name!r} lists an area twice in reaches")
        return self


class Cell(Frozen):
    """The robot: its hands, and the table cut into areas by lines along one axis.

    `areas` run from the robot's left (largest y, smallest u) to its right; `lines[i]` lies
    between `areas[i]` and `areas[i + 1]`, so there is one line fewer than areas.  A thing
    exactly on a line counts in the area more hands reach (the shared one), else the first."""

    name: str = "custom"
    axis: Literal["y"] = "y"  # the lines run along x and cut y; a later version adds grids
    areas: tuple[CellArea, ...] = Field(min_length=1)
    lines: tuple[CellLine, ...]
    hands: tuple[CellHand, ...] = Field(min_length=1)

    @model_validator(mode="after")
    def _consistent(self) -> Cell:
        areas = [a.name for a in self.areas]
        for what, names in (("area", areas), ("hand", [h.name for h in self.hands])):
            twice = sorted({n for n in names if names.count(n) > 1})
            if twice:
                raise ValueError(f"cell: {what} names used twice: {', '.join(twice)}")
        if len(self.lines) != len(self.areas) - 1:
            raise ValueError(
                f"cell: {len(self.areas)} areas need {len(self.areas) - 1} lines between them, "
                f"got {len(self.lines)}"
            )
        for a, b in zip(self.lines, self.lines[1:], strict=False):
            if not (b.y < a.y and b.u > a.u):
                raise ValueError(
                    f"cell: lines go from the robot's left to its right, y falling and u rising; "
                    f"{a.name!r} (y {a.y:g}, u {a.u:g}) and {b.name!r} (y {b.y:g}, u {b.u:g}) "
                    "are not"
                )
        both = sorted(set(areas) & set(self.hand_names))
        if both:
            raise ValueError(f"cell: names used for a hand and an area: {', '.join(both)}")
        for hand in self.hands:
            unknown = [a for a in hand.reaches if a not in areas]
            if unknown:
                raise ValueError(
                    f"cell: hand {hand.name!r} reaches unknown areas {', '.join(unknown)}; "
                    f"the areas are {', '.join(areas)}"
                )
        return self

    def check_on(self, table: Table) -> None:
        """Raise ValueError unless the cell's areas tile this table and every area is reached.

        The lines must cut the table strictly inside its y range (else an area would be
        empty or off the table); an area no hand reaches would hold things no plan can move."""
        outside = [line for line in self.lines if not table.y_min < line.y < table.y_max]
        if outside:
            line = outside[0]
            raise ValueError(
                f"cell {self.name!r}: {line.name!r} at y {line.y:g} is not inside the table "
                f"(y {table.y_min:g}..{table.y_max:g}), so the areas do not tile the table"
            )
        unreached = [a for a in self.area_names if not self.hands_reaching(a)]
        if unreached:
            raise ValueError(
                f"cell {self.name!r}: no hand reaches {', '.join(unreached)}; every area needs "
                "a hand that reaches it"
            )

    @property
    def hand_names(self) -> tuple[str, ...]:
        return tuple(h.name for h in self.hands)

    @property
    def area_names(self) -> tuple[str, ...]:
        return tuple(a.name for a in self.areas)

    def area(self, name: str) -> CellArea:
        for a in self.areas:
            if a.name == name:
                return a
        raise KeyError(name)

    def hands_reaching(self, area: str) -> tuple[str, ...]:
        return tuple(h.name for h in self.hands if area in h.reaches)

    def area_at_y(self, y: float) -> str:
        """The area of a table position's y: above the first line's y is the first area."""
        return self._area_at(y, [line.y for line in self.lines], falling=True)

    def area_at_u(self, u: float) -> str:
        """The area of an image column: left of the first line's column is the first area."""
        return self._area_at(u, [line.u for line in self.lines], falling=False)

    def _area_at(self, value: float, cuts: list[float], falling: bool) -> str:
        sign = -1.0 if falling else 1.0
        v, cuts = sign * value, [sign * c for c in cuts]  # now rising through the areas
        bounds = [-math.inf, *cuts, math.inf]
        candidates = [a.name for i, a in enumerate(self.areas) if bounds[i] <= v <= bounds[i + 1]]
        # On a line: the area more hands reach, where either side's hand can take it.
        return max(candidates, key=lambda name: len(self.hands_reaching(name)))


NICOL_AREA_LABELS = {
    Area.LEFT: "the left area",
    Area.OVERLAP: "the overlap area in the middle",
    Area.RIGHT: "the right area",
}
NICOL_MOUNTS = {"left": Position(x=0.3, y=0.45, z=1.05), "right": Position(x=0.3, y=-0.45, z=1.05)}


@cache
def nicol_cell(lines: AreaLines = AreaLines()) -> Cell:  # noqa: B008 -- frozen, hashable
    """The paper's NICOL robot: hands left and right, the left, overlap and right areas."""
    return Cell(
        name="nicol",
        areas=tuple(CellArea(name=a.pddl_name, label=NICOL_AREA_LABELS[a]) for a in Area),
        lines=(
            CellLine(name="left line", y=lines.left_y, u=lines.left_u),
            CellLine(name="right line", y=lines.right_y, u=lines.right_u),
        ),
        hands=tuple(
            CellHand(
                name=side.value,
                mount=NICOL_MOUNTS[side.value],
                home=side.pddl_name,
                reaches=(side.pddl_name, Area.OVERLAP.pddl_name),
            )
            for side in (Area.LEFT, Area.RIGHT)
        ),
    )


def _lines_of(cell: Cell) -> AreaLines | None:
    """The NICOL view of a cell's lines: defined for cells cut by exactly two lines."""
    if len(cell.lines) != 2:
        return None
    left, right = cell.lines
    return AreaLines(left_y=left.y, right_y=right.y, left_u=left.u, right_u=right.u)


# --- what is on the table -------------------------------------------------------------


class SceneObject(_OmitsUnset):
    """A movable thing on the table, with what it affords.

    A detector may give only a box: then the recognizer reads the area from the box, and
    `position` is None."""

    _omitted_when_none: ClassVar[tuple[str, ...]] = ("label",)

    name: PddlName
    kind: str  # one of OBJECT_KINDS
    color: str | None = None
    label: str | None = None  # how a person says it, any language: "la tasse jaune"
    position: Position | None = None
    bbox: BoundingBox | None = None
    graspable: bool = True
    bulky: bool = False  # too big for one hand: pushed by one, lifted by two
    container: bool = False
    has_water: bool = False

    @model_validator(mode="after")
    def _known_and_placed(self) -> SceneObject:
        if self.kind not in OBJECT_KINDS:
            raise ValueError(
                f"object {self.name!r} has unknown kind {self.kind!r}; known kinds: "
                f"{', '.join(OBJECT_KINDS)}"
            )
        if self.position is None and self.bbox is None:
            raise ValueError(f"object {self.name!r} needs a position, a bbox or both")
        return self


class PointKind(StrEnum):
    HAND_ORIGIN = "hand_origin"
    STORE = "store"
    SERVE = "serve"
    HANDOVER = "handover"
    TRAY = "tray"


class ScenePoint(Frozen):
    """A named place: where a hand rests, where things are stored, served or handed over."""

    name: PddlName
    kind: PointKind
    label: str  # how a person would say it: "the store point on the brown box"
    position: Position
    bbox: BoundingBox | None = None
    releasable: bool = True
    accessible: bool = True


class Human(Frozen):
    position: Position


class Scene(_OmitsUnset):
    _omitted_when_none: ClassVar[tuple[str, ...]] = ("cell",)

    table: Table = Table()
    lines: AreaLines = AreaLines()
    objects: tuple[SceneObject, ...]
    points: tuple[ScenePoint, ...]
    human: Human
    cell: Cell | None = None  # None: the NICOL cell, cut by `lines`

    @model_validator(mode="before")
    @classmethod
    def _lines_from_cell(cls, data: Any) -> Any:
        # A scene that gives its cell gives its lines there; `lines` is their NICOL view.
        if not isinstance(data, dict) or data.get("cell") is None or "lines" in data:
            return data
        try:
            cell = data["cell"] if isinstance(data["cell"], Cell) else Cell(**data["cell"])
        except (TypeError, ValueError):
            return data  # the cell's own validation says what is wrong with it
        lines = _lines_of(cell)
        return {**data, "lines": lines} if lines is not None else data

    @model_validator(mode="after")
    def _consistent(self) -> Scene:
        self._check_names()
        if self.cell is not None and "lines" in self.model_fields_set:
            derived = _lines_of(self.cell)
            if derived is not None and derived != self.lines:
                raise ValueError(
                    "the scene gives its area lines twice, in lines and in cell.lines, and "
                    "they differ; give them once, in cell.lines"
                )
        for thing in (*self.objects, *self.points):
            if thing.position is not None and not self.table.holds(thing.position):
                t = self.table
                raise ValueError(
                    f"{thing.name!r} at x {thing.position.x:g}, y {thing.position.y:g} is off "
                    f"the table (x {t.x_min:g}..{t.x_max:g}, y {t.y_min:g}..{t.y_max:g})"
                )
        self._check_reach()
        self.robot_cell.check_on(self.table)
        return self

    def _check_reach(self) -> None:
        """Every object must lie in an area some hand reaches: name those that do not."""
        from llmmap.scene.recognizer import recognize  # it reads scenes: imported late

        cell = self.robot_cell
        layout = recognize(self)
        stranded = [
            f"{o.name} (in {area})"
            for o in self.objects
            if not cell.hands_reaching(area := layout.area_name_of(o.name))
        ]
        if stranded:
            raise ValueError(
                f"the hands of cell {cell.name!r} cannot reach {', '.join(stranded)}: no hand "
                "reaches those areas"
            )

    def _check_names(self) -> None:
        names = [o.name for o in self.objects] + [p.name for p in self.points]
        dup = sorted({n for n in names if names.count(n) > 1})
        if dup:
            raise ValueError(f"names used twice in the scene: {', '.join(dup)}")
        cell = self.robot_cell
        taken = {
            **{h: "a hand" for h in cell.hand_names},
            **{a: "an area" for a in cell.area_names},
            **{spot_name(o.name): f"the start point of {o.name}" for o in self.objects},
        }
        clashes = [f"{n!r} (already {taken[n]})" for n in names if n in taken]
        if clashes:
            raise ValueError(f"names the scene cannot use: {', '.join(clashes)}")

    @property
    def robot_cell(self) -> Cell:
        """The cell the scene gives, or the NICOL cell cut by its lines."""
        return self.cell if self.cell is not None else nicol_cell(self.lines)

    def object(self, name: str) -> SceneObject:
        for o in self.objects:
            if o.name == name:
                return o
        raise KeyError(name)

    def point(self, name: str) -> ScenePoint:
        for p in self.points:
            if p.name == name:
                return p
        raise KeyError(name)

    def points_of(self, kind: PointKind) -> tuple[ScenePoint, ...]:
        return tuple(p for p in self.points if p.kind == kind)


class SceneFile(Scene):
    """A scene as a file of its own (`llmmap scene`, `llmmap plan --scene`)."""

    format: Literal["llmmap.scene/1"] = SCENE_FORMAT

    @model_serializer(mode="wrap")
    def _omit_none(self, handler: SerializerFunctionWrapHandler) -> dict[str, Any]:
        data = super()._omit_none(handler)
        return {"format": data.pop("format"), **data}  # first, where a reader looks for it

    @classmethod
    def of(cls, scene: Scene) -> SceneFile:
        return cls(**{name: getattr(scene, name) for name in Scene.model_fields})

    def scene(self) -> Scene:
        """The plain scene, as a task embeds it."""
        return Scene(**{name: getattr(self, name) for name in Scene.model_fields})
