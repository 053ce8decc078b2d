"""The scene in plain words, as the problem writer (an LLM or a person) reads it."""

from __future__ import annotations

from llmmap.scene.model import Cell, Scene, SceneObject, ScenePoint, spot_name
from llmmap.scene.recognizer import SceneLayout


def area_text(cell: Cell, area: str) -> str:
    """'the left area (only the left hand reaches it)', from the cell's labels and reach."""
    hands = cell.hands_reaching(area)
    if not hands:
        reach = "no hand reaches it"
    elif len(hands) == 1:
        reach = f"only the {hands[0]} hand reaches it"
    elif len(hands) == 2 == len(cell.hands):
        reach = "both hands reach it"
    else:
        reach = f"the hands {', '.join(hands[:-1])} and {hands[-1]} reach it"
    return f"{cell.area(area).label} ({reach})"


def describe_scene(scene: Scene, layout: SceneLayout) -> str:
    """Return every object, point and the human with its area, one line each."""
    cell = scene.robot_cell
    lines = ["Areas:", *(f"- {a}: {area_text(cell, a)}" for a in cell.area_names)]
    lines += ["Objects:", *(_object_line(o, layout, cell) for o in scene.objects)]
    lines += ["Points:", *(_point_line(p, layout) for p in scene.points)]
    lines.append(f"Human: stands in front of {area_text(cell, layout.human_area_name)}.")
    straddling = layout.straddling
    if straddling:
        lines.append("Boxes on a line (area decided by the box centre):")
        lines += [
            f"- {r.name}: crosses the {r.straddles}, counted in {r.area_name}" for r in straddling
        ]
    return "\n".join(lines)


def _object_line(o: SceneObject, layout: SceneLayout, cell: Cell) -> str:
    what = " ".join(filter(None, (o.color, o.kind)))
    if o.label:
        what += f" ({o.label})"
    two = "both" if len(cell.hands) == 2 else "two hands at once"
    affords = [
        name
        for name, on in (
            ("graspable", o.graspable),
            (f"bulky: pushed by one hand, lifted by {two}", o.bulky),
            ("container", o.container),
            ("has water", o.has_water),
        )
        if on
    ]
    if not o.graspable:
        affords.append("not graspable with one hand")
    return (
        f"- {o.name}: {what}, in {layout.area_name_of(o.name)}, starts at point "
        f"{spot_name(o.name)}; {', '.join(affords)}"
    )


def _point_line(p: ScenePoint, layout: SceneLayout) -> str:
    reach = "accessible" if p.accessible else "not accessible"
    release = "releasable" if p.releasable else "not releasable (what is brought here stays held)"
    return (
        f"- {p.name}: {p.kind.value} point, {p.label}, in {layout.area_name_of(p.name)}; "
        f"{reach}, {release}"
    )
