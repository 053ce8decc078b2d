"""The table scene as perception reports it: objects, named points, the human, the area lines.

Coordinates follow the robot's frame, in metres: x from back to front, y from the
robot's right to its left, z up.  The camera looks along +x, so the robot's left
(larger y) is on the image's left (smaller u).
"""

from __future__ import annotations

from enum import StrEnum

from pydantic import BaseModel, ConfigDict, Field, model_validator


class Area(StrEnum):
    LEFT = "left"
    OVERLAP = "overlap"
    RIGHT = "right"

    @property
    def pddl_name(self) -> str:
        return f"{self.value}_area"


class Frozen(BaseModel):
    model_config = ConfigDict(frozen=True, extra="forbid")


class Position(Frozen):
    x: float
    y: float
    z: float = 0.83


class BoundingBox(Frozen):
    """A detector box in image pixels: u grows to the right, v grows downwards."""

    u_min: float
    v_min: float
    u_max: float
    v_max: float

    @model_validator(mode="after")
    def _ordered(self) -> BoundingBox:
        if self.u_min > self.u_max or self.v_min > self.v_max:
            raise ValueError("bounding box needs u_min <= u_max and v_min <= v_max")
        return self

    @property
    def u_centre(self) -> float:
        return (self.u_min + self.u_max) / 2


class AreaLines(Frozen):
    """Where the two black lines that bound the overlap area are.

    On the table: the left line at y = left_y, the right line at y = right_y.
    In the camera image: the same lines at pixel columns left_u < right_u.
    """

    left_y: float = 0.2
    right_y: float = -0.2
    left_u: float = 280.0
    right_u: float = 360.0

    @model_validator(mode="after")
    def _ordered(self) -> AreaLines:
        if self.right_y >= self.left_y:
            raise ValueError("area lines need right_y < left_y")
        if self.left_u >= self.right_u:
            raise ValueError("area lines need left_u < right_u in the image")
        return self


class Table(Frozen):
    x_min: float = 0.3
    x_max: float = 1.0
    y_min: float = -0.8
    y_max: float = 0.8
    height: float = 0.83


class SceneObject(Frozen):
    """A movable thing on the table, with what it affords."""

    name: str = Field(pattern=r"^[a-z][a-z0-9_]*$")
    kind: str  # cup, fruit, bowl, block
    color: str | None = None
    position: Position
    bbox: BoundingBox | None = None
    graspable: bool = True
    bulky: bool = False  # too big for one hand: pushed by one, lifted by two
    container: bool = False
    has_water: bool = False


class PointKind(StrEnum):
    HAND_ORIGIN = "hand_origin"
    STORE = "store"
    SERVE = "serve"
    HANDOVER = "handover"
    TRAY = "tray"


class ScenePoint(Frozen):
    """A named place: where a hand rests, where things are stored, served or handed over."""

    name: str = Field(pattern=r"^[a-z][a-z0-9_]*$")
    kind: PointKind
    label: str  # how a person would say it: "the store point on the brown box"
    position: Position
    bbox: BoundingBox | None = None
    releasable: bool = True
    accessible: bool = True


class Human(Frozen):
    position: Position


class Scene(Frozen):
    table: Table = Table()
    lines: AreaLines = AreaLines()
    objects: tuple[SceneObject, ...]
    points: tuple[ScenePoint, ...]
    human: Human

    @model_validator(mode="after")
    def _unique_names(self) -> Scene:
        names = [o.name for o in self.objects] + [p.name for p in self.points]
        dup = sorted({n for n in names if names.count(n) > 1})
        if dup:
            raise ValueError(f"names used twice in the scene: {', '.join(dup)}")
        return self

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
