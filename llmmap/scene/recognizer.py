"""The rule-based area recognizer of the paper: positions or boxes against the area lines."""

from __future__ import annotations

from enum import StrEnum

from llmmap.errors import SceneError
from llmmap.scene.model import Area, AreaLines, BoundingBox, Frozen, Position, Scene


class Evidence(StrEnum):
    POSITION = "position"
    BBOX = "bbox"


class Recognition(Frozen):
    """The area found for one object or point, how, and which line its box crossed, if any."""

    name: str
    area: Area
    evidence: Evidence
    straddles: str | None = None  # "left line" or "right line"


class SceneLayout(Frozen):
    """The areas of every object, point and the human, as the planner's initial state needs."""

    items: tuple[Recognition, ...]
    human_area: Area

    def area_of(self, name: str) -> Area:
        for r in self.items:
            if r.name == name:
                return r.area
        raise SceneError(f"the scene has no object or point named {name!r}")

    @property
    def straddling(self) -> tuple[Recognition, ...]:
        return tuple(r for r in self.items if r.straddles)


def area_from_position(position: Position, lines: AreaLines) -> Area:
    """Left of the left line is the left area, right of the right line the right area."""
    if position.y > lines.left_y:
        return Area.LEFT
    if position.y < lines.right_y:
        return Area.RIGHT
    return Area.OVERLAP


def _area_from_column(u: float, lines: AreaLines) -> Area:
    if u < lines.left_u:
        return Area.LEFT
    if u > lines.right_u:
        return Area.RIGHT
    return Area.OVERLAP


def area_from_bbox(box: BoundingBox, lines: AreaLines) -> tuple[Area, str | None]:
    """Return the area of a box, and the line it straddles (decided then by its centre)."""
    crossed = [
        name
        for name, u in (("left line", lines.left_u), ("right line", lines.right_u))
        if box.u_min < u < box.u_max
    ]
    if not crossed:
        return _area_from_column(box.u_centre, lines), None
    return _area_from_column(box.u_centre, lines), " and ".join(crossed)


def recognize(scene: Scene, prefer: Evidence = Evidence.BBOX) -> SceneLayout:
    """Assign every object and point to an area, from its box where it has one (if preferred)."""
    items = []
    for thing in (*scene.objects, *scene.points):
        if prefer == Evidence.BBOX and thing.bbox is not None:
            area, line = area_from_bbox(thing.bbox, scene.lines)
            items.append(
                Recognition(name=thing.name, area=area, evidence=Evidence.BBOX, straddles=line)
            )
        else:
            area = area_from_position(thing.position, scene.lines)
            items.append(Recognition(name=thing.name, area=area, evidence=Evidence.POSITION))
    return SceneLayout(
        items=tuple(items), human_area=area_from_position(scene.human.position, scene.lines)
    )
