"""The true goal judged from the objects' poses in the simulator, not from the symbolic state.

Tolerances are what a person checking the table would accept."""

from __future__ import annotations

import math
from collections.abc import Iterator

import numpy as np

from llmmap.errors import InputError
from llmmap.simulate.world import World
from llmmap.tasks.model import (
    RearrangeTarget,
    ServeBothTarget,
    ServeFruitTarget,
    ServeWaterTarget,
    StackAndServeTarget,
    StackBlockTarget,
    Task,
)

# A block is on another when its bottom is within this of the other's top ...
STACK_Z_TOL = 0.012
# ... and their centres are closer than this sideways (under half a 5 cm block).
STACK_XY_TOL = 0.02
# A pile's bottom block lies on the tray when inside it, bottom within this of its top.
TRAY_Z_TOL = 0.012
# Objects tilted more than this from upright have toppled (blocks, cups, the bowl).
TOPPLE_ANGLE = math.radians(25)
# A served object's middle within this of the serve point; a stored cup's bottom likewise.
POINT_TOL = 0.03
# Fruit counts as in the bowl with its centre this far inside the bowl's wall, at most this
# high above the bowl's bottom.
BOWL_INSIDE_MARGIN = 0.005
BOWL_HEIGHT_TOL = 0.08
# Water is in a cup when at least this share of the beads is inside it.
BEADS_IN_SHARE = 0.5
# Below this height under the table top, an object has fallen off the table.
FALLEN = 0.05
UPRIGHT_KINDS = ("block", "cup", "bowl")


def tilt(world: World, name: str) -> float:
    rotation = world.pose(name)[1]
    return float(np.arccos(np.clip(rotation[2, 2], -1.0, 1.0)))


def fallen_or_toppled(world: World, task: Task, held: set[str]) -> Iterator[tuple[str, str]]:
    """Yield (object, why) for every object that is off the table or tipped over."""
    table = task.scene.table.height
    for obj in task.scene.objects:
        position = world.pose(obj.name)[0]
        if position[2] < table - FALLEN:
            yield obj.name, f"{obj.name} fell off the table (at z = {position[2]:.2f} m)"
        elif obj.kind in UPRIGHT_KINDS and obj.name not in held:
            angle = tilt(world, obj.name)
            if angle > TOPPLE_ANGLE:
                yield obj.name, f"{obj.name} toppled ({math.degrees(angle):.0f}° from upright)"


def unmet_goal(world: World, task: Task, holders: dict[str, set[str]]) -> list[str]:
    """What of the task's true goal does not hold; `holders` maps an object to its hands."""
    target = task.target
    if isinstance(target, StackBlockTarget):
        return _stack(world, task, target.piles, target.tray, holders)
    if isinstance(target, ServeFruitTarget):
        return _fruit(world, target.fruits, target.bowl) + _served(
            world, task, target.bowl, target.serve_point, holders, both=True
        )
    if isinstance(target, ServeWaterTarget):
        return _water(world, task, target, holders)
    if isinstance(target, StackAndServeTarget):
        return _stack(world, task, (target.tower,), target.tray, holders) + _served(
            world, task, target.cup, target.serve_point, holders, both=False
        )
    if isinstance(target, ServeBothTarget):
        both = target.served == target.bowl
        return (
            _beads(world, target.target_cup)
            + _fruit(world, target.fruits, target.bowl)
            + _served(world, task, target.served, target.serve_point, holders, both=both)
        )
    if isinstance(target, RearrangeTarget):
        return _rearranged(world, task, target, holders)
    raise InputError(
        "the simulator judges the goals of the task families (llmmap tasks); "
        "this task has no answer key it knows"
    )


def check_judgeable(task: Task) -> None:
    """Refuse, before simulating, a task whose goal the judge cannot read from poses."""
    if task.target is None:
        raise InputError(
            "the simulator judges the goals of the task families (llmmap tasks); a custom "
            "task's goal cannot be checked from poses yet"
        )


def _point(task: Task, name: str) -> np.ndarray:
    p = task.scene.point(name).position
    return np.array([p.x, p.y, p.z])


def _stack(world, task, piles, tray_name: str, holders) -> list[str]:
    unmet = []
    tray = _point(task, tray_name)
    half = 0.1  # the tray's half size
    for pile in piles:
        bottom = world.pose(pile[0])[0]
        if np.max(np.abs(bottom[:2] - tray[:2])) > half or abs(bottom[2] - tray[2]) > TRAY_Z_TOL:
            unmet.append(f"{pile[0]} is not on the tray")
        for lower, upper in zip(pile, pile[1:], strict=False):
            a, b = world.pose(lower)[0], world.pose(upper)[0]
            top = a[2] + world.shapes[lower].height
            side = float(np.linalg.norm(b[:2] - a[:2]))
            if abs(b[2] - top) > STACK_Z_TOL or side > STACK_XY_TOL:
                unmet.append(
                    f"{upper} is not on {lower} ({side * 100:.1f} cm aside, "
                    f"{(b[2] - top) * 100:+.1f} cm above its top)"
                )
        for name in pile:
            if holders.get(name):
                unmet.append(f"{name} is still held")
    return unmet


def _fruit(world, fruits, bowl_name: str) -> list[str]:
    unmet = []
    bowl, rotation = world.pose(bowl_name)
    shape = world.shapes[bowl_name]
    for fruit in fruits:
        local = rotation.T @ (world.pose(fruit)[0] - bowl)
        inside = math.hypot(local[0], local[1]) < shape.radius - BOWL_INSIDE_MARGIN
        if not (inside and -0.01 < local[2] < BOWL_HEIGHT_TOL):
            unmet.append(f"{fruit} is not in the {bowl_name}")
    return unmet


def _beads(world, cup: str) -> list[str]:
    beads = list(world.beads)
    inside = sum(_in_cup(world, cup, b) for b in beads)
    if not beads or inside < BEADS_IN_SHARE * len(beads):
        return [f"{cup} has {inside} of {len(beads)} water beads"]
    return []


def _rearranged(world, task, target: RearrangeTarget, holders) -> list[str]:
    unmet = []
    lines = task.scene.lines
    for move in target.moves:
        at = world.pose(move.object)[0]
        if move.point is not None:
            away = float(np.linalg.norm(at[:2] - _point(task, move.point)[:2]))
            if away > POINT_TOL:
                unmet.append(f"{move.object} is not at {move.point} ({away * 100:.1f} cm away)")
        else:
            y = at[1]
            inside = {
                "left": y > lines.left_y,
                "overlap": lines.right_y <= y <= lines.left_y,
                "right": y < lines.right_y,
            }
            if not inside.get(str(move.area).removesuffix("_area"), False):
                unmet.append(f"{move.object} is not in the {move.area}")
        if holders.get(move.object):
            unmet.append(f"{move.object} is still held")
    return unmet


def _water(world, task, target: ServeWaterTarget, holders) -> list[str]:
    unmet = _beads(world, target.target_cup)
    store = _point(task, target.store_point)
    cup = world.pose(target.source_cup)[0]
    if np.linalg.norm(cup - store) > POINT_TOL:
        unmet.append(
            f"{target.source_cup} is not on {target.store_point} "
            f"({np.linalg.norm(cup - store) * 100:.1f} cm away)"
        )
    if holders.get(target.source_cup):
        unmet.append(f"{target.source_cup} is still held")
    unmet += _served(world, task, target.target_cup, target.serve_point, holders, both=False)
    return unmet


def _in_cup(world: World, cup: str, bead: str) -> bool:
    position, rotation = world.pose(cup)
    shape = world.shapes[cup]
    local = rotation.T @ (world.pose(bead)[0] - position)
    return math.hypot(local[0], local[1]) < shape.radius and 0 < local[2] < shape.height


def _served(world, task, name: str, serve: str, holders, both: bool) -> list[str]:
    unmet = []
    middle = world.pose(name)[0] + [0, 0, world.shapes[name].height / 2]
    away = float(np.linalg.norm(middle - _point(task, serve)))
    if away > POINT_TOL:
        unmet.append(f"{name} is not at {serve} ({away * 100:.1f} cm away)")
    hands = holders.get(name, set())
    if len(hands) < (2 if both else 1):
        needed = "both hands" if both else "a hand"
        unmet.append(f"{name} is not held by {needed} at {serve}")
    return unmet
