"""Stack-and-serve: build a named tower on the tray, then hand a cup to the person."""

from __future__ import annotations

import random
from collections.abc import Callable, Sequence

from llmmap.pddl.model import Atom
from llmmap.pddl.writer import goal_to_pddl
from llmmap.scene.model import Area, Frozen, Scene
from llmmap.tasks import stackblock
from llmmap.tasks.common import (
    HUMAN_WORDS,
    Placer,
    fixed_spots,
    hand_origins,
    handover_points,
    human_in_front_of,
    make_object,
    oxford_join,
    pick_variant,
    serve_point,
    tray_before,
)
from llmmap.tasks.model import StackAndServeTarget, Task

FAMILY = "stack-and-serve"
DESCRIPTION = (
    "build a tower of 2 or 3 named blocks on the tray in front of the human, then hand the cup "
    "to the human"
)
CUP_COLOURS = ("green", "yellow", "blue")
CUP_SIZE = 0.07


class Layout(Frozen):
    height: int  # blocks in the tower
    human: Area
    cup: Area

    @property
    def label(self) -> str:
        return f"tower of {self.height}, human {self.human.value}, cup {self.cup.value}"


VARIANTS = tuple(
    Layout(height=h, human=a, cup=c) for h in (2, 3) for a in Area for c in (Area.LEFT, Area.RIGHT)
)


def goal(tower: Sequence[str], tray: str, cup: str, serve: str) -> tuple[Atom, ...]:
    """The tower on the tray, its top free; the cup held at the serve point."""
    return (*stackblock.goal([tower], tray), Atom("object_at_point", (cup, serve)))


def generate(seed: int) -> Task:
    rng = random.Random(seed)
    layout = pick_variant(VARIANTS, seed)
    cup_colour = rng.choice(CUP_COLOURS)
    colours = rng.sample([c for c in stackblock.PALETTE if c != cup_colour], layout.height)
    areas = rng.sample(list(Area), layout.height)
    human = human_in_front_of(rng, layout.human)
    placer = Placer(rng, fixed_spots())
    blocks = tuple(
        make_object(
            f"{c}_block",
            "block",
            placer.place(a, stackblock.BLOCK_SIZE),
            stackblock.BLOCK_SIZE,
            color=c,
        )
        for c, a in zip(colours, areas, strict=True)
    )
    cup = make_object(
        f"{cup_colour}_cup",
        "cup",
        placer.place(layout.cup, CUP_SIZE),
        CUP_SIZE,
        color=cup_colour,
        container=True,
    )
    tray = tray_before(human)
    serve = serve_point(human)
    scene = Scene(
        objects=(*blocks, cup),
        points=(*hand_origins(), *handover_points(releasable=True), tray, serve),
        human=human,
    )
    target = StackAndServeTarget(
        tower=tuple(b.name for b in blocks), tray=tray.name, cup=cup.name, serve_point=serve.name
    )
    words = _Words(
        human=rng.choice(HUMAN_WORDS),
        cup=f"the {cup_colour} {rng.choice(('cup', 'mug'))}" if rng.random() < 0.7 else "the cup",
    )
    instruction = rng.choice(TEMPLATES)(rng, colours, words)
    return Task(
        family=FAMILY,
        seed=seed,
        variant=layout.label,
        scene=scene,
        instruction=instruction,
        goal_pddl=goal_to_pddl(goal(target.tower, target.tray, target.cup, target.serve_point)),
        target=target,
    )


class _Words(Frozen):
    human: str
    cup: str


def _named(rng: random.Random, colour: str) -> str:
    return rng.choice((colour, f"the {colour} block"))


def _bottom_up(rng: random.Random, tower: Sequence[str], w: _Words) -> str:
    blocks = oxford_join([_named(rng, c) for c in tower])
    return (
        f"build a tower of {blocks} from bottom to top on the tray, then hand {w.cup} to the "
        f"{w.human}"
    )


def _chain(rng: random.Random, tower: Sequence[str], w: _Words) -> str:
    chain = " on ".join(_named(rng, c) for c in reversed(tower))
    return f"stack {chain} on the tray in front of the {w.human} and give the {w.human} {w.cup}"


def _steps(rng: random.Random, tower: Sequence[str], w: _Words) -> str:
    steps = [f"put the {tower[0]} block on the tray"]
    steps += [f"the {c} one on top of it" for c in tower[1:]]
    return f"{', '.join(steps)}; then serve {w.cup} to the {w.human}"


def _cup_first(rng: random.Random, tower: Sequence[str], w: _Words) -> str:
    middle = "".join(f", then {c}" for c in tower[1:-1])
    return (
        f"the {w.human} wants {w.cup}: bring it over, and make a pile on the tray with "
        f"{tower[0]} at the bottom{middle} and {tower[-1]} on top"
    )


def _top_down(rng: random.Random, tower: Sequence[str], w: _Words) -> str:
    listed = ", ".join(reversed(tower))
    return (
        f"first stack the blocks on the tray, top to bottom: {listed}. Then pass {w.cup} to "
        f"the {w.human}."
    )


def _serve_then_pile(rng: random.Random, tower: Sequence[str], w: _Words) -> str:
    chain = " on top of ".join(f"the {c} block" for c in reversed(tower))
    return f"give {w.cup} to the {w.human} and pile {chain} on the tray"


TEMPLATES: tuple[Callable[[random.Random, Sequence[str], _Words], str], ...] = (
    _bottom_up,
    _chain,
    _steps,
    _cup_first,
    _top_down,
    _serve_then_pile,
)
