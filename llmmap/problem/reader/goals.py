"""What was asked for, request by request, and the goal atoms each means.

The meanings are the project's goal conventions (see README, "The built-in reader"): e.g. a
thing put at a point is let go there, a served thing is held at the serve point, with both
hands when it is bulky.  Requests are collected over the whole instruction first, because
some need the others: a pour with no cup named into fills the cup another clause serves.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from itertools import product

from llmmap.errors import TranslationError
from llmmap.pddl.model import Atom
from llmmap.problem.initial_state import spot_name
from llmmap.problem.reader.references import SceneWords, listing
from llmmap.problem.reader.towers import Pile, said
from llmmap.scene.model import PointKind


@dataclass(frozen=True)
class Fill:
    """Water into target, from source (either may be left for the other clauses to name)."""

    target: str | None
    source: str | None


@dataclass(frozen=True)
class PutIn:
    thing: str
    container: str


@dataclass(frozen=True)
class PutOn:
    thing: str
    support: str


@dataclass(frozen=True)
class PutAt:
    thing: str
    point: str
    pushed: bool = False


@dataclass(frozen=True)
class PutBack:
    thing: str


@dataclass(frozen=True)
class ToArea:
    thing: str
    area: str
    pushed: bool = False


@dataclass(frozen=True)
class Serve:
    thing: str


@dataclass(frozen=True)
class Lift:
    thing: str
    hands: tuple[str, ...] | None  # None: the hand of the thing's side, both if bulky
    # "take the blue cup": held only if nothing else is asked of it ("take the blue cup and
    # pour it into the yellow one" pours, and leaves nothing held)
    weak: bool = False
    pair: bool = False  # "with both hands": the two hands that can hold it together
    each: bool = False  # "one in each hand": things in different hands, each its side's


@dataclass(frozen=True)
class Wanted:
    """'the person would like the apple': served when nothing else is."""

    thing: str


@dataclass(frozen=True)
class Tower:
    pile: Pile


Request = Fill | PutIn | PutOn | PutAt | PutBack | ToArea | Serve | Lift | Wanted | Tower
# The order goal atoms are written in, by the kind of request that asked for them.
_ORDER = (Fill, PutIn, Tower, PutOn, PutAt, PutBack, ToArea, Serve, Lift)


def goal_atoms(requests: Sequence[Request], sw: SceneWords) -> tuple[Atom, ...]:
    each = [r for r in requests if isinstance(r, Lift) and r.each]
    if each:
        chosen = iter(_each_hand(each, sw))
        requests = [next(chosen) if r in each else r for r in requests]
    requests = _settled(_later_wins(requests, sw))
    fills = _complete_fills([r for r in requests if isinstance(r, Fill)], sw)
    atoms: list[Atom] = []
    for kind in _ORDER:
        mine = [r for r in requests if isinstance(r, kind)]
        if kind is Fill:
            atoms += [Atom("has_water", (t,)) for t in fills]
        elif kind is PutIn:
            atoms += sorted({Atom("on", (r.thing, r.container)) for r in mine})
        else:
            for r in mine:
                atoms += _atoms(r, sw)
    return _consistent(atoms, sw)


_PLACING = (PutAt, PutBack, ToArea, Serve, PutOn, PutIn, Lift)


def _later_wins(requests: Sequence[Request], sw: SceneWords) -> list[Request]:
    """'Move the cup to the right, then push it back to the left': where a later request puts
    a thing somewhere an earlier one cannot also hold, the later one is meant."""
    kept: list[Request] = []
    for r in requests:
        if isinstance(r, Lift):  # "grab the cup and hold it with the left hand"
            held = [k for k in kept if isinstance(k, Lift) and k.thing == r.thing]
            if held and r.hands is None:
                continue  # "hold it with your right hand and keep holding it"
            kept = [k for k in kept if k not in held]
        if isinstance(r, _PLACING):
            new = _placing_atoms(r, sw)
            kept = [
                k
                for k in kept
                if not (
                    isinstance(k, _PLACING)
                    and k.thing == r.thing
                    and _clash(_placing_atoms(k, sw) | new, r.thing, sw)
                )
            ]
        kept.append(r)
    return kept


def _placing_atoms(r: Request, sw: SceneWords) -> set[Atom]:
    if isinstance(r, PutIn):
        return {Atom("on", (r.thing, r.container))}
    return set(_atoms(r, sw))


def _clash(atoms: set[Atom], thing: str, sw: SceneWords) -> bool:
    """Whether one thing cannot have all these at once: two places, two supports, held and
    free, held and resting on something, free at a point where nothing may be let go."""
    mine = [a for a in atoms if a.args[0] == thing]
    points = {a.args[1] for a in mine if a.predicate == "object_at_point"}
    areas = {a.args[1] for a in mine if a.predicate == "object_at_area"}
    supports = {a.args[1] for a in mine if a.predicate == "on"}
    free = any(a.predicate == "is_free" for a in mine)
    held = any(a.predicate == "lifting" for a in mine)
    kept_held = any(p in sw.names and not sw.point(p).releasable for p in points)
    return (
        len(points) > 1
        or len(areas) > 1
        or len(supports) > 1
        or bool(points and supports)
        or any(p in sw.area and sw.area[p] not in areas for p in points if areas)
        or (free and (held or kept_held))
        or (held and bool(supports))
    )


def _settled(requests: Sequence[Request]) -> list[Request]:
    """A served thing is held already ('give the cup to the person, holding it'); a block
    picked up to be stacked is let go on the pile ('grab the red block and put it on the
    tray'); what the person wants is served only when nothing else is."""
    served = {r.thing for r in requests if isinstance(r, Serve)}
    piled = {b for r in requests if isinstance(r, Tower) for b in r.pile.blocks}
    used = {n for r in requests if not isinstance(r, Lift) for n in _things_of(r)}
    kept = [
        r
        for r in requests
        if not (isinstance(r, Lift) and (r.thing in served | piled or (r.weak and r.thing in used)))
    ]
    return [
        Serve(r.thing) if isinstance(r, Wanted) else r
        for r in kept
        if not (isinstance(r, Wanted) and served)
    ]


def _things_of(r: Request) -> set[str]:
    if isinstance(r, Tower):
        return set(r.pile.blocks)
    if isinstance(r, Fill):
        return {n for n in (r.target, r.source) if n}
    if isinstance(r, PutIn):
        return {r.thing, r.container}
    if isinstance(r, PutOn):
        return {r.thing, r.support}
    return {r.thing}


def _atoms(r: Request, sw: SceneWords) -> list[Atom]:
    if isinstance(r, Tower):
        return _tower(r.pile)
    if isinstance(r, PutOn):
        return [Atom("on", (r.thing, r.support)), Atom("is_free", (r.thing,))]
    if isinstance(r, PutAt):
        if r.point == _serve_point(sw, required=False):
            return _atoms(Serve(r.thing), sw)  # what is put at the serve point stays held
        at = Atom("object_at_point", (r.thing, r.point))
        return [at] if r.pushed else [at, Atom("is_free", (r.thing,))]
    if isinstance(r, PutBack):
        stores = sw.scene.points_of(PointKind.STORE)
        point = stores[0].name if len(stores) == 1 else spot_name(r.thing)
        return _atoms(PutAt(r.thing, point), sw)
    if isinstance(r, ToArea):
        at = Atom("object_at_area", (r.thing, r.area))
        bulky = sw.obj(r.thing).bulky
        return [at] if r.pushed or bulky else [at, Atom("is_free", (r.thing,))]
    if isinstance(r, Serve):
        point = _serve_point(sw)
        at = Atom("object_at_point", (r.thing, point))
        if not sw.obj(r.thing).bulky:
            return [at]
        return [at, *_lifting(r.thing, _serving_pair(r.thing, point, sw))]
    assert isinstance(r, Lift)
    if r.pair:
        return _lifting(r.thing, sw.cell.pair_for(sw.area[r.thing], f"the {said(r.thing)}"))
    return _lifting(r.thing, r.hands or _lifting_hands(r.thing, sw))


def _tower(pile: Pile) -> list[Atom]:
    blocks = pile.blocks
    atoms = [Atom("object_at_point", (blocks[0], pile.point))] if pile.point else []
    atoms += [Atom("on", (up, down)) for down, up in zip(blocks, blocks[1:], strict=False)]
    return [*atoms, Atom("is_free", (blocks[-1],))]


def _lifting(thing: str, hands: Sequence[str]) -> list[Atom]:
    return [Atom("lifting", (thing, h)) for h in hands]


def _lifting_hands(thing: str, sw: SceneWords) -> tuple[str, ...]:
    """Bulky things take two hands; others the hand of their side: the first in the cell's
    order that reaches the thing (on NICOL the left in the middle)."""
    if sw.obj(thing).bulky:
        return sw.cell.pair_for(sw.area[thing], f"the {said(thing)}")
    return (sw.cell.first_reaching(sw.area[thing]),)


def _serving_pair(thing: str, point: str, sw: SceneWords) -> tuple[str, ...]:
    """A bulky thing is held out at the serve point by two hands that both reach it there."""
    return sw.cell.pair_for(sw.area[point], f"the {said(thing)} at the serve point")


def _each_hand(lifts: Sequence[Lift], sw: SceneWords) -> list[Lift]:
    """'One in each hand': on two hands the first thing in the first hand; on more, each
    in the hand of its side, which must differ."""
    hands = sw.cell.hand_names
    if len(hands) == 2 and len(lifts) == 2:
        return [Lift(r.thing, (h,)) for r, h in zip(lifts, hands, strict=True)]
    reaching = [sw.scene.robot_cell.hands_reaching(sw.area[r.thing]) for r in lifts]
    for hands_chosen in product(*reaching):  # in cell order: the first that gives each its own
        if len(set(hands_chosen)) == len(hands_chosen):
            return [Lift(r.thing, (h,)) for r, h in zip(lifts, hands_chosen, strict=True)]
    things = listing([said(r.thing) for r in lifts])
    raise TranslationError(f"'each hand' for the {things}: no hand of its own reaches each")


def _serve_point(sw: SceneWords, required: bool = True) -> str | None:
    serves = sw.scene.points_of(PointKind.SERVE)
    if len(serves) == 1:
        return serves[0].name
    if not required:
        return None
    if not serves:
        raise TranslationError("the scene has no serve point to hand things to the person at")
    names = listing([p.name for p in serves], "or")
    raise TranslationError(f"the scene has several serve points ({names}); name one")


def _complete_fills(fills: Sequence[Fill], sw: SceneWords) -> list[str]:
    """The containers to fill: named ones, else the one container the source can fill."""
    named = list(dict.fromkeys(f.target for f in fills if f.target))
    for f in fills:
        if f.source and not sw.obj(f.source).has_water:
            raise TranslationError(f"the {said(f.source)} has no water to pour")
        if f.source and f.source in named and len(named) == 1 and f.target is None:
            raise TranslationError(f"cannot pour the {said(f.source)} into itself")
    if any(f.target is None for f in fills) and not named:
        named.append(_only_other_container(fills, sw))
    for f in fills:
        if f.target and f.target == f.source:
            raise TranslationError(f"cannot pour the {said(f.source)} into itself")
        if f.target and not sw.obj(f.target).container:
            raise TranslationError(f"the {said(f.target)} cannot hold water")
    return named


def _only_other_container(fills: Sequence[Fill], sw: SceneWords) -> str:
    sources = {f.source for f in fills if f.source}
    if not sources:
        full = [o.name for o in sw.scene.objects if o.has_water]
        if len(full) != 1:
            raise TranslationError("could not tell which cup to pour from")
        sources = set(full)
    source = sw.obj(next(iter(sources)))
    others = [o for o in sw.scene.objects if o.container and o.name not in sources]
    same_kind = [o for o in others if o.kind == source.kind]
    chosen = same_kind if len(same_kind) == 1 else others
    if len(chosen) != 1:
        raise TranslationError(f"could not tell which container the {said(source.name)} goes into")
    return chosen[0].name


def _consistent(atoms: Sequence[Atom], sw: SceneWords) -> tuple[Atom, ...]:
    """One copy of each atom; nothing free with a block on it; nothing in two places."""
    covered = {a.args[1] for a in atoms if a.predicate == "on" and not sw.obj(a.args[1]).container}
    out = [
        a for a in dict.fromkeys(atoms) if not (a.predicate == "is_free" and a.args[0] in covered)
    ]
    for predicate in ("object_at_point", "object_at_area"):
        where: dict[str, str] = {}
        for a in out:
            if a.predicate == predicate and where.setdefault(a.args[0], a.args[1]) != a.args[1]:
                raise TranslationError(
                    f"the {said(a.args[0])} is asked to be at both {where[a.args[0]]} and "
                    f"{a.args[1]}"
                )
    return tuple(out)
