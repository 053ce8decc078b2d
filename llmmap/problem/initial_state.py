"""The initial state that perception gives: objects, points and areas as PDDL atoms."""

from __future__ import annotations

from llmmap.domain import HANDS
from llmmap.errors import SceneError
from llmmap.pddl.model import Atom
from llmmap.scene.model import Cell, Scene, spot_name
from llmmap.scene.recognizer import SceneLayout, recognize


def scene_objects(scene: Scene) -> dict[str, str]:
    """Return the PDDL objects of a scene with their types (hands are domain constants)."""
    objects = {area: "area" for area in _planned_cell(scene).area_names}
    objects |= {p.name: "point" for p in scene.points}
    for o in scene.objects:
        objects[spot_name(o.name)] = "point"
        objects[o.name] = "object"
    return objects


def initial_atoms(scene: Scene, layout: SceneLayout | None = None) -> frozenset[Atom]:
    """Return the atoms true at the start, with areas from the recognizer."""
    layout = layout or recognize(scene)
    atoms = set()
    for hand in _planned_cell(scene).hands:
        atoms |= {Atom("control", (hand.name,)), Atom("available", (hand.name,))}
        atoms.add(Atom("arm_at", (hand.name, hand.home)))
        atoms |= {Atom("arm_access", (hand.name, a)) for a in hand.reaches}
    for p in scene.points:
        atoms.add(Atom("point_at", (p.name, layout.area_name_of(p.name))))
        if p.accessible:
            atoms.add(Atom("is_accessible", (p.name,)))
        if p.releasable:
            atoms.add(Atom("is_releasable", (p.name,)))
    for o in scene.objects:
        area = layout.area_name_of(o.name)
        spot = spot_name(o.name)
        atoms |= {
            Atom("object_at_area", (o.name, area)),
            Atom("object_at_point", (o.name, spot)),
            Atom("point_at", (spot, area)),
            Atom("is_accessible", (spot,)),
            Atom("is_releasable", (spot,)),
            Atom("is_free", (o.name,)),
        }
        flags = {
            "is_graspable": o.graspable,
            "is_bulky": o.bulky,
            "is_container": o.container,
            "has_water": o.has_water,
        }
        atoms |= {Atom(pred, (o.name,)) for pred, on in flags.items() if on}
    return frozenset(atoms)


def _planned_cell(scene: Scene) -> Cell:
    """The scene's cell, if the domain can plan for its hands: its joint skills name two."""
    cell = scene.robot_cell
    if set(cell.hand_names) != set(HANDS):
        raise SceneError(
            f"the bimanual domain plans for the hands {' and '.join(HANDS)}; the scene's cell "
            f"{cell.name!r} has {', '.join(cell.hand_names)}"
        )
    return cell
