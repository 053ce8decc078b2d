"""The initial state that perception gives: objects, points and areas as PDDL atoms."""

from __future__ import annotations

from dataclasses import replace
from itertools import combinations

from llmmap.pddl.model import Atom, Problem
from llmmap.scene.model import Cell, Scene, spot_name
from llmmap.scene.recognizer import SceneLayout, recognize


def scene_objects(scene: Scene) -> dict[str, str]:
    """Return the PDDL objects of a scene with their types: the cell's hands (in cell order) and
    areas, the points, and every object with its start point."""
    cell = scene.robot_cell
    objects = {hand: "hand" for hand in cell.hand_names}
    objects |= {area: "area" for area in cell.area_names}
    objects |= {p.name: "point" for p in scene.points}
    for o in scene.objects:
        objects[spot_name(o.name)] = "point"
        objects[o.name] = "object"
    return objects


def initial_atoms(scene: Scene, layout: SceneLayout | None = None) -> frozenset[Atom]:
    """Return the atoms true at the start, with areas from the recognizer."""
    layout = layout or recognize(scene)
    atoms = set(hand_atoms(scene.robot_cell))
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


def hand_atoms(cell: Cell) -> frozenset[Atom]:
    """What the robot cell says of its hands: each is controlled, available, mounted over its
    home area and reaches its areas; every two distinct hands are partners for a joint skill,
    listed once per pair, the first in cell order first."""
    atoms = set(partner_atoms(cell))
    for hand in cell.hands:
        atoms |= {Atom("control", (hand.name,)), Atom("available", (hand.name,))}
        atoms.add(Atom("arm_at", (hand.name, hand.home)))
        atoms |= {Atom("arm_access", (hand.name, a)) for a in hand.reaches}
    return frozenset(atoms)


def partner_atoms(cell: Cell) -> frozenset[Atom]:
    """The (partners h1 h2) facts: one per unordered pair of distinct hands, in cell order."""
    return frozenset(Atom("partners", pair) for pair in combinations(cell.hand_names, 2))


def complete_hands(problem: Problem, cell: Cell) -> tuple[Problem, str | None]:
    """The problem with the cell's hand objects and partners facts it lacks, and a line saying
    what was added (None when nothing was).

    The hands are the robot's, not the writer's to invent: a problem written for the domain
    before hands were objects (when left and right were its constants) declares no hands and
    lists no partners, and means the cell's own."""
    missing = [h for h in cell.hand_names if h not in problem.objects]
    pairs = sorted(partner_atoms(cell) - problem.init)
    if not missing and not pairs:
        return problem, None
    objects = {**{h: "hand" for h in missing}, **problem.objects}
    done = []
    if missing:
        done.append(f"the hand objects {', '.join(missing)}")
    if pairs:
        done.append(f"the partners facts {' '.join(str(a) for a in pairs)}")
    note = f"completed from the scene's cell {cell.name!r}: {' and '.join(done)}"
    metadata = {**problem.metadata, "completed": note}
    completed = replace(problem, objects=objects, init=problem.init | set(pairs), metadata=metadata)
    return completed, note
