"""The rule-based area recognizer of the paper: positions or boxes against the area lines.

The areas and lines are the scene's cell (`Scene.robot_cell`): the NICOL cell's three areas
by default, any number of areas cut along y otherwise."""

from __future__ import annotations

from enum import StrEnum
from typing import Any

from pydantic import model_validator

from llmmap.errors import SceneError
from llmmap.scene.model import (
    Area,
    AreaLines,
    BoundingBox,
    Cell,
    Frozen,
    Position,
    Scene,
    nicol_cell,
)


class Evidence(StrEnum):
    POSITION = "position"
    BBOX = "bbox"


class Recognition(Frozen):
    """The area found for one object or point, how, and which line its box crossed, if any.

    `area_name` is the cell's (PDDL) name of the area; `area` the same as a NICOL area, or
    None when the scene's cell has other areas."""

    name: str
    area: Area | None
    area_name: str
    evidence: Evidence
    straddles: str | None = None  # "left line", "right line" or "left line and right line"

    @model_validator(mode="before")
    @classmethod
    def _fill_area_name(cls, data: Any) -> Any:
        # Built with only the NICOL `area`, the PDDL name follows from it.
        if isinstance(data, dict) and "area_name" not in data and data.get("area") is not None:
            return {**data, "area_name": Area(data["area"]).pddl_name}
        return data


class SceneLayout(Frozen):
    """The areas of every object, point and the human, as the planner's initial state needs."""

    items: tuple[Recognition, ...]
    human_area: Area | None
    human_area_name: str

    def recognition(self, name: str) -> Recognition:
        for r in self.items:
            if r.name == name:
                return r
        raise SceneError(f"the scene has no object or point named {name!r}")

    def area_of(self, name: str) -> Area:
        """The NICOL area of a thing; a scene with another cell asks `area_name_of`."""
        r = self.recognition(name)
        if r.area is None:
            raise SceneError(f"{name!r} is in {r.area_name}, which is not an area of NICOL")
        return r.area

    def area_name_of(self, name: str) -> str:
        """The PDDL name of the area a thing is in, whatever the cell."""
        return self.recognition(name).area_name

    @property
    def straddling(self) -> tuple[Recognition, ...]:
        return tuple(r for r in self.items if r.straddles)


def area_from_position(position: Position, lines: AreaLines) -> Area:
    """Left of the left line is the left area, right of the right line the right area."""
    return Area(Area.from_pddl(nicol_cell(lines).area_at_y(position.y)))


def area_from_bbox(box: BoundingBox, lines: AreaLines) -> tuple[Area, str | None]:
    """Return the area of a box, and the line it straddles (decided then by its centre)."""
    name, crossed = cell_area_from_bbox(box, nicol_cell(lines))
    return Area(Area.from_pddl(name)), crossed


def cell_area_from_bbox(box: BoundingBox, cell: Cell) -> tuple[str, str | None]:
    """The cell's area of a box by its centre column, and the lines the box crosses."""
    crossed = [line.name for line in cell.lines if box.u_min < line.u < box.u_max]
    return cell.area_at_u(box.u_centre), " and ".join(crossed) or None


def recognize(scene: Scene, prefer: Evidence = Evidence.BBOX) -> SceneLayout:
    """Assign every object and point to an area, from its box where it has one (if preferred).

    A thing with only a box (a detector that gives no position) is read from its box."""
    cell = scene.robot_cell
    items = []
    for thing in (*scene.objects, *scene.points):
        if thing.bbox is not None and (prefer == Evidence.BBOX or thing.position is None):
            name, line = cell_area_from_bbox(thing.bbox, cell)
            evidence = Evidence.BBOX
        else:
            name, line, evidence = cell.area_at_y(thing.position.y), None, Evidence.POSITION
        items.append(
            Recognition(
                name=thing.name,
                area=Area.from_pddl(name),
                area_name=name,
                evidence=evidence,
                straddles=line,
            )
        )
    human = cell.area_at_y(scene.human.position.y)
    return SceneLayout(items=tuple(items), human_area=Area.from_pddl(human), human_area_name=human)
