"""Rearrange: move 3 or 4 named things to named points or areas; some must cross the table,
which no single hand reaches end to end, so they are handed over in the middle."""

from __future__ import annotations

import random
from collections.abc import Callable, Sequence

from llmmap.pddl.model import Atom
from llmmap.pddl.writer import goal_to_pddl
from llmmap.scene.camera import bbox_for
from llmmap.scene.model import Area, Frozen, PointKind, Position, Scene, ScenePoint
from llmmap.tasks.common import (
    Placer,
    fixed_spots,
    hand_origins,
    handover_points,
    human_in_front_of,
    make_object,
    oxford_join,
    pick_variant,
)
from llmmap.tasks.model import Move, RearrangeTarget, Task

FAMILY = "rearrange"
DESCRIPTION = (
    "move 3 or 4 named blocks and cups to named mats, boards or areas; 2 or 3 of them cross "
    "the table and need a handover"
)
SIZES = {"block": 0.05, "cup": 0.07}
COLOURS = {"block": ("red", "white", "black", "green"), "cup": ("yellow", "blue", "pink")}
MAT_SIZE = 0.1
# The named places on each side: (name, how a person calls it).
PLACES = {
    Area.LEFT: (("cork_mat", "the cork mat"), ("wooden_board", "the wooden board")),
    Area.RIGHT: (("rubber_mat", "the rubber mat"), ("metal_plate", "the metal plate")),
}
AREA_WORDS = {
    Area.LEFT: ("the left area", "the left side", "the left side of the table", "the left"),
    Area.RIGHT: ("the right area", "the right side", "the right side of the table", "the right"),
    Area.OVERLAP: ("the middle", "the overlap area", "the middle of the table"),
}
HANDOVER_WORDS = {"handover_1": "handover point 1", "handover_2": "handover point 2"}


class Layout(Frozen):
    things: int  # how many are moved
    crossing: int  # how many of them cross the table
    to_area: bool  # whether one goes to an area rather than a point

    @property
    def label(self) -> str:
        area = ", one to an area" if self.to_area else ""
        return f"{self.things} things, {self.crossing} crossing{area}"


VARIANTS = tuple(
    Layout(things=n, crossing=c, to_area=a) for n in (3, 4) for c in (2, 3) for a in (False, True)
)


def goal(moves: Sequence[Move]) -> tuple[Atom, ...]:
    """Each thing at its point or in its area, and let go there."""
    atoms: list[Atom] = []
    for m in moves:
        if m.point:
            atoms.append(Atom("object_at_point", (m.object, m.point)))
        else:
            atoms.append(Atom("object_at_area", (m.object, m.area or "")))
        atoms.append(Atom("is_free", (m.object,)))
    return tuple(atoms)


class _Plan(Frozen):
    """One thing to move: what it is, where it starts and where it goes."""

    kind: str
    colour: str
    start: Area
    goal: Area
    point: str | None  # None: the area

    @property
    def name(self) -> str:
        return f"{self.colour}_{self.kind}"

    @property
    def said(self) -> str:
        return f"the {self.colour} {self.kind}"


def _plans(rng: random.Random, layout: Layout) -> list[_Plan]:
    kinds = ["block", "cup", *rng.choices(("block", "cup"), k=layout.things - 2)]
    rng.shuffle(kinds)
    colours = {k: rng.sample(COLOURS[k], kinds.count(k)) for k in SIZES}
    free = {
        **{a: [p for p, _ in places] for a, places in PLACES.items()},
        Area.OVERLAP: list(HANDOVER_WORDS),
    }
    for names in free.values():
        rng.shuffle(names)
    area_index = rng.randrange(layout.things) if layout.to_area else -1
    first_side = rng.choice((Area.LEFT, Area.RIGHT))
    plans = []
    for i, kind in enumerate(kinds):
        colour = colours[kind].pop()
        if i < layout.crossing:  # crossings alternate sides, so each side keeps a free place
            start = first_side if i % 2 == 0 else _other(first_side)
            goal_area = _other(start)
        else:
            start = rng.choice(list(Area))
            reach = list(Area) if start == Area.OVERLAP else [start, Area.OVERLAP]
            open_ = [a for a in reach if free[a] or i == area_index]
            goal_area = rng.choice(open_)
        point = None if i == area_index else free[goal_area].pop()
        plans.append(
            _Plan(
                kind=kind,
                colour=colour,
                start=start,
                goal=goal_area,
                point=point,
            )
        )
    rng.shuffle(plans)
    return plans


def _other(side: Area) -> Area:
    return Area.RIGHT if side == Area.LEFT else Area.LEFT


def generate(seed: int) -> Task:
    rng = random.Random(seed)
    layout = pick_variant(VARIANTS, seed)
    plans = _plans(rng, layout)
    placer = Placer(rng, fixed_spots())
    places = [
        _place_point(name, label, placer.place(area, MAT_SIZE))
        for area, named in PLACES.items()
        for name, label in named
    ]
    objects = tuple(
        make_object(
            p.name,
            p.kind,
            placer.place(p.start, SIZES[p.kind]),
            SIZES[p.kind],
            color=p.colour,
            container=p.kind == "cup",
        )
        for p in plans
    )
    human = human_in_front_of(rng, rng.choice(list(Area)))
    scene = Scene(
        objects=objects,
        points=(*hand_origins(), *handover_points(releasable=True), *places),
        human=human,
    )
    moves = tuple(
        Move(object=p.name, point=p.point, area=None if p.point else p.goal.pddl_name)
        for p in plans
    )
    phrases = [_destination(rng, p) for p in plans]
    instruction = rng.choice(TEMPLATES)(rng, plans, phrases)
    return Task(
        family=FAMILY,
        seed=seed,
        variant=layout.label,
        scene=scene,
        instruction=instruction,
        goal_pddl=goal_to_pddl(goal(moves)),
        target=RearrangeTarget(moves=moves),
    )


def _place_point(name: str, label: str, at: Position) -> ScenePoint:
    side = "left" if at.y > 0 else "right"
    return ScenePoint(
        name=name,
        kind=PointKind.TRAY,
        label=f"{label} on the {side} of the table",
        position=at,
        bbox=bbox_for(at, MAT_SIZE),
    )


def _destination(rng: random.Random, p: _Plan) -> str:
    """Where a thing goes, as a person says it: 'the cork mat', 'the left side'."""
    if p.point is None:
        return rng.choice(AREA_WORDS[p.goal])
    if p.point in HANDOVER_WORDS:
        return HANDOVER_WORDS[p.point]
    return dict(PLACES[p.goal])[p.point]


def _on(destination: str) -> str:
    """The preposition for a place: on a mat or point, in an area."""
    area = any(destination in words for words in AREA_WORDS.values())
    return f"in {destination}" if area else f"on {destination}"


def _put_list(rng: random.Random, plans: Sequence[_Plan], where: Sequence[str]) -> str:
    return "put " + oxford_join([f"{p.said} {_on(w)}" for p, w in zip(plans, where, strict=True)])


def _move_list(rng: random.Random, plans: Sequence[_Plan], where: Sequence[str]) -> str:
    moves = [f"{p.said} to {w}" for p, w in zip(plans, where, strict=True)]
    return "please move " + ", ".join(moves[:-1]) + f", and {moves[-1]}"


def _need(rng: random.Random, plans: Sequence[_Plan], where: Sequence[str]) -> str:
    wanted = [f"{p.said} {_on(w)}" for p, w in zip(plans, where, strict=True)]
    return "I need " + oxford_join(wanted)


def _sentences(rng: random.Random, plans: Sequence[_Plan], where: Sequence[str]) -> str:
    said = [f"{p.said.capitalize()} goes {_to(w)}." for p, w in zip(plans, where, strict=True)]
    return " ".join(said)


def _to(destination: str) -> str:
    """'to the left side', but 'on the cork mat'."""
    return f"to {destination}" if _on(destination).startswith("in") else _on(destination)


def _tidy(rng: random.Random, plans: Sequence[_Plan], where: Sequence[str]) -> str:
    moves = [f"{p.said} to {w}" for p, w in zip(plans, where, strict=True)]
    return "tidy up the table: " + oxford_join(moves)


def _first_then(rng: random.Random, plans: Sequence[_Plan], where: Sequence[str]) -> str:
    moves = [f"{p.said} over to {w}" for p, w in zip(plans, where, strict=True)]
    middle = "".join(f", then {m}" for m in moves[1:-1])
    return f"first bring {moves[0]}{middle}, and finally {moves[-1]}"


TEMPLATES: tuple[Callable[[random.Random, Sequence[_Plan], Sequence[str]], str], ...] = (
    _put_list,
    _move_list,
    _need,
    _sentences,
    _tidy,
    _first_then,
)
