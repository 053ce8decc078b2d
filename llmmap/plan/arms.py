"""The `arms-cross` rule as facts for `arms.lp`, the step encoding's extra clash constraints.

A pair of ground actions cannot stand for the rule: where a move_above, place, place_in or
pour works depends on where the thing below (or poured over) is in the state, which no
ground action fixes (a block on a pile is wherever the pile's base lies).  So the encoding
derives, per step, the point of every thing it needs (`where`) from the state before the
step, and each hand's touched points from the classes chosen: exact per member, because a
member's own points come through `sel`, which holds for the one member that applies.  Two
hands in mount order whose touched points are closer than the clearance cannot share a step.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING

from llmmap.pddl.grounding import GroundTask
from llmmap.pddl.model import Atom
from llmmap.plan.parallel import AT_POINT, RESTS_ON, ParallelRule

if TYPE_CHECKING:
    from llmmap.plan.optimal import ActionClass

ARMS_PROGRAM = "arms.lp"
# The domain's static facts of reach: a point lies in an area; a hand reaches an area.
POINT_IN_AREA = "point_at"
REACHES_AREA = "arm_access"


@dataclass(frozen=True)
class ArmFacts:
    facts: tuple[str, ...]
    members: frozenset[int]  # members whose own points the encoding must name (mem, mpre)


def arm_facts(
    task: GroundTask,
    classes: Sequence[ActionClass],
    num: Mapping[Atom, int],
    hands: Mapping[str, int],
    rule: ParallelRule,
) -> ArmFacts:
    """Return the facts of `arms.lp` for the classes (numbered as in the encoding), or none
    when the rule keeps no arms apart."""
    mounted = [h for h in rule.hands if h in hands]
    if not rule.safe or len(mounted) < 2:
        return ArmFacts((), frozenset())
    out: list[str] = []
    points: dict[str, int] = {}
    things: dict[str, int] = {}
    needed: set[str] = set()
    watched: set[int] = set()

    def point(p: str) -> int:
        return points.setdefault(p, len(points))

    def thing(o: str) -> int:
        needed.add(o)
        return things.setdefault(o, len(things))

    for k, c in enumerate(classes):
        occupied = set(task.actions[c.members[0]].hands) & set(mounted)
        if not occupied or occupied == set(mounted):
            continue  # no hand of the rule, or all of them: no partner in its step
        if len(occupied) > 1:
            out.append(f"shared({k}).")
        reaches = [rule.reach(task.actions[i]) for i in c.members]
        common_points = frozenset.intersection(*(p for p, _ in reaches))
        common_things = frozenset.intersection(*(t for _, t in reaches))
        out += [f"tpt({k},{point(p)})." for p in sorted(common_points)]
        out += [f"tref({k},{thing(o)})." for o in sorted(common_things)]
        for i, (own_points, own_things) in zip(c.members, reaches, strict=True):
            rest = [f"tptm({i},{point(p)})." for p in sorted(own_points - common_points)]
            rest += [f"trefm({i},{thing(o)})." for o in sorted(own_things - common_things)]
            if rest:
                out += rest
                watched.add(i)
    out += _place_facts(task, num, rule, needed, point, thing)
    out += _sight_facts(task, hands, mounted, points)
    for i, lower in enumerate(mounted):
        out += [f"below({hands[lower]},{hands[upper]})." for upper in mounted[i + 1 :]]
    for p, i in points.items():
        for q, j in points.items():
            if rule.too_close(rule.y[p], rule.y[q]):
                out.append(f"close({i},{j}).")
    return ArmFacts(tuple(out), frozenset(watched))


def _sight_facts(
    task: GroundTask, hands: Mapping[str, int], mounted: Sequence[str], points: Mapping[str, int]
) -> list[str]:
    """`sees(H,P)`: hand H may work at a thing lying at point P.  A hand works only on things
    in an area it reaches (the domain's `arm_access`, `point_at`), and a thing lies in the
    area of its point, or of the pile it rests on; so a thing's place outside the hand's
    areas never counts for it.  A point of no area, or a task without reach facts, is seen
    by every hand.  This only keeps the encoding small: the executor checks the plan with
    every place counted."""
    area_of: dict[str, set[str]] = {}
    reached: dict[str, set[str]] = {}
    for f in task.init:
        if f.predicate == POINT_IN_AREA and len(f.args) == 2:
            area_of.setdefault(f.args[0], set()).add(f.args[1])
        elif f.predicate == REACHES_AREA and len(f.args) == 2:
            reached.setdefault(f.args[0], set()).add(f.args[1])
    out = []
    for h in mounted:
        for p, i in points.items():
            if not reached or p not in area_of or area_of[p] & reached.get(h, set()):
                out.append(f"sees({hands[h]},{i}).")
    return out


def _place_facts(task, num, rule, needed, point, thing) -> list[str]:
    """Where the needed things can be, and what they can rest on (adding those too): fluents
    as `placed(F,O,P)`, `rests(F,O,O2)`; facts that hold throughout as `placed0`, `rests0`.
    A point without a position in the scene bounds nothing, as in the executor."""
    places = {f for f in task.facts if f.predicate in (AT_POINT, *RESTS_ON) and len(f.args) == 2}
    out: list[str] = []
    done: set[str] = set()
    while needed - done:
        o = sorted(needed - done)[0]
        done.add(o)
        for f in sorted(f for f in places if f.args[0] == o):
            static = f not in num
            if static and f not in task.init:
                continue  # never true
            other = f.args[1]
            if f.predicate == AT_POINT and other not in rule.y:
                continue
            if f.predicate == AT_POINT:
                where = f"{thing(o)},{point(other)}"
                out.append(f"placed0({where})." if static else f"placed({num[f]},{where}).")
            else:
                pair = f"{thing(o)},{thing(other)}"
                out.append(f"rests0({pair})." if static else f"rests({num[f]},{pair}).")
    return out
