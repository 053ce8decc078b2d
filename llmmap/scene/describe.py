"""The scene in plain words, as the problem writer (an LLM or a person) reads it."""

from __future__ import annotations

from llmmap.problem.initial_state import spot_name
from llmmap.scene.model import Area, Scene, SceneObject, ScenePoint
from llmmap.scene.recognizer import SceneLayout

_AREA_TEXT = {
    Area.LEFT: "the left area (only the left hand reaches it)",
    Area.OVERLAP: "the overlap area in the middle (both hands reach it)",
    Area.RIGHT: "the right area (only the right hand reaches it)",
}


def describe_scene(scene: Scene, layout: SceneLayout) -> str:
    """Return every object, point and the human with its area, one line each."""
    lines = ["Areas:", *(f"- {a.pddl_name}: {text}" for a, text in _AREA_TEXT.items())]
    lines += ["Objects:", *(_object_line(o, layout) for o in scene.objects)]
    lines += ["Points:", *(_point_line(p, layout) for p in scene.points)]
    lines.append(f"Human: stands in front of {_AREA_TEXT[layout.human_area]}.")
    straddling = layout.straddling
    if straddling:
        lines.append("Boxes on a line (area decided by the box centre):")
        lines += [
            f"- {r.name}: crosses the {r.straddles}, counted in {r.area.pddl_name}"
            for r in straddling
        ]
    return "\n".join(lines)


def _object_line(o: SceneObject, layout: SceneLayout) -> str:
    what = " ".join(filter(None, (o.color, o.kind)))
    affords = [
        name
        for name, on in (
            ("graspable", o.graspable),
            ("bulky: pushed by one hand, lifted by both", o.bulky),
            ("container", o.container),
            ("has water", o.has_water),
        )
        if on
    ]
    if not o.graspable:
        affords.append("not graspable with one hand")
    return (
        f"- {o.name}: {what}, in {layout.area_of(o.name).pddl_name}, starts at point "
        f"{spot_name(o.name)}; {', '.join(affords)}"
    )


def _point_line(p: ScenePoint, layout: SceneLayout) -> str:
    reach = "accessible" if p.accessible else "not accessible"
    release = "releasable" if p.releasable else "not releasable (what is brought here stays held)"
    return (
        f"- {p.name}: {p.kind.value} point, {p.label}, in {layout.area_of(p.name).pddl_name}; "
        f"{reach}, {release}"
    )
