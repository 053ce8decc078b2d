"""StackBlock: stack the chosen blocks into one or two piles on the tray in front of the human."""

from __future__ import annotations

import random
from collections.abc import Callable, Sequence

from llmmap.errors import InputError
from llmmap.pddl.model import Atom
from llmmap.pddl.writer import goal_to_pddl
from llmmap.scene.model import Area, Frozen, Scene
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
    tray_before,
)
from llmmap.tasks.model import StackBlockTarget, Task

PALETTE = ("red", "yellow", "purple", "black", "green", "blue", "orange", "white", "pink", "brown")
SHAPES = {4: ((2, 2), (3, 1), (4, 0)), 5: ((2, 3), (4, 1), (5, 0))}
BLOCK_SIZE = 0.05
NUMBER = ("zero", "one", "two", "three", "four", "five", "six", "seven", "eight", "nine", "ten")

Pile = tuple[str, ...]  # colours, bottom first


class Layout(Frozen):
    shape: tuple[int, ...]  # pile sizes as the paper writes them: (4, 0) is one pile of four
    human: Area

    @property
    def label(self) -> str:
        return f"piles ({', '.join(map(str, self.shape))}), human {self.human.value}"


def description(n_blocks: int) -> str:
    shapes = " or ".join(str(s) for s in SHAPES[n_blocks])
    return f"stack {n_blocks} blocks into piles {shapes} on the tray in front of the human"


def goal(piles: Sequence[Sequence[str]], tray: str) -> tuple[Atom, ...]:
    """Each pile: bottom on the tray, each block on the one below, the top free (not held)."""
    atoms: list[Atom] = []
    for pile in piles:
        atoms.append(Atom("object_at_point", (pile[0], tray)))
        atoms += [Atom("on", (upper, lower)) for lower, upper in zip(pile, pile[1:], strict=False)]
        atoms.append(Atom("is_free", (pile[-1],)))
    return tuple(atoms)


def family_generator(n_blocks: int) -> Callable[[int], Task]:
    """Return the generator of the paper's family with n blocks: 3 pile shapes × 3 human areas."""
    layouts = tuple(Layout(shape=s, human=a) for s in SHAPES[n_blocks] for a in Area)

    def generate(seed: int) -> Task:
        return _generate(seed, f"stackblock-{n_blocks}", pick_variant(layouts, seed))

    return generate


def stackblock_task(seed: int, n_blocks: int, piles_shape: Sequence[int] | None = None) -> Task:
    """Return a task with any number of blocks, by default in two piles as even as can be."""
    if not 1 <= n_blocks <= len(PALETTE):
        raise InputError(f"StackBlock takes 1 to {len(PALETTE)} blocks, got {n_blocks}")
    even = (n_blocks - n_blocks // 2, n_blocks // 2)
    shape = tuple(piles_shape) if piles_shape is not None else even
    if any(s < 0 for s in shape) or sum(shape) != n_blocks or not any(shape):
        raise InputError(f"pile sizes {shape} do not add up to {n_blocks} blocks")
    layout = pick_variant(tuple(Layout(shape=shape, human=a) for a in Area), seed)
    return _generate(seed, f"stackblock-{n_blocks}", layout)


def _generate(seed: int, family: str, layout: Layout) -> Task:
    rng = random.Random(seed)
    sizes = [s for s in layout.shape if s > 0]
    colors = rng.sample(PALETTE, sum(sizes))
    piles: list[Pile] = []
    for size in sizes:
        piles.append(tuple(colors[:size]))
        colors = colors[size:]
    blocks = [c for pile in piles for c in pile]
    # Every area gets a block when there are enough, so both hands and the overlap take part.
    areas = [*Area][: len(blocks)] + [rng.choice([*Area]) for _ in blocks[3:]]
    rng.shuffle(areas)
    human = human_in_front_of(rng, layout.human)
    placer = Placer(rng, fixed_spots())
    objects = tuple(
        make_object(f"{c}_block", "block", placer.place(area, BLOCK_SIZE), BLOCK_SIZE, color=c)
        for c, area in zip(blocks, areas, strict=True)
    )
    tray = tray_before(human)
    scene = Scene(
        objects=objects,
        points=(*hand_origins(), *handover_points(releasable=True), tray),
        human=human,
    )
    target = StackBlockTarget(
        piles=tuple(tuple(f"{c}_block" for c in pile) for pile in piles), tray=tray.name
    )
    return Task(
        family=family,
        seed=seed,
        variant=layout.label,
        scene=scene,
        instruction=_instruction(rng, piles),
        goal_pddl=goal_to_pddl(goal(target.piles, target.tray)),
        target=target,
    )


# ---- instructions: one style per sentence, piles in random order, varied words -------------


class _Words(Frozen):
    human: str
    pile: str  # pile, tower or stack
    put: str


def _instruction(rng: random.Random, piles: Sequence[Pile]) -> str:
    words = _Words(
        human=rng.choice(HUMAN_WORDS),
        pile=rng.choice(("pile", "tower", "stack")),
        put=rng.choice(("put", "place", "set")),
    )
    order = list(piles)
    rng.shuffle(order)
    style = rng.choice(_STYLES)
    return style(rng, order, words)


def _block(rng: random.Random, color: str) -> str:
    return rng.choice((color, f"the {color} block"))


def _paper(rng: random.Random, piles: Sequence[Pile], w: _Words) -> str:
    """The paper's own wording: top first, joined by 'over'."""
    n = sum(map(len, piles))
    chains = [" over ".join(reversed(p)) for p in piles]
    start = f"stack the selected {NUMBER[n]} blocks"
    where = f"on the tray right in front of the {w.human}"
    if len(piles) == 1:
        return f"{start} in one {w.pile} {where}: {chains[0]}"
    listed = f" and one {w.pile} is ".join(chains)
    return f"{start} in {NUMBER[len(piles)]} {w.pile}s {where}, where one {w.pile} is {listed}"


def _bottom_up_list(rng: random.Random, piles: Sequence[Pile], w: _Words) -> str:
    order = rng.choice(("from bottom to top", "bottom to top", "starting from the bottom"))
    lists = [oxford_join([_block(rng, c) for c in p]) for p in piles]
    if len(piles) == 1:
        return f"build a {w.pile} of {lists[0]} {order} on the tray in front of the {w.human}"
    return (
        f"build two {w.pile}s on the tray in front of the {w.human}, {order}: one of {lists[0]} "
        f"and another of {lists[1]}"
    )


def _step_by_step(rng: random.Random, piles: Sequence[Pile], w: _Words) -> str:
    def one(pile: Pile) -> str:
        steps = [f"{w.put} the {pile[0]} block on the tray"]
        for c in pile[1:-1]:
            steps.append(f"the {c} one {rng.choice(('on it', 'on top of it', 'on top of that'))}")
        if len(pile) > 1:
            steps.append(f"the {pile[-1]} one {rng.choice(('on top', 'on top of that'))}")
        return oxford_join(steps)

    first = f"for the {w.human}, {one(piles[0])}"
    if len(piles) == 1:
        return first
    return f"{first}; then start another {w.pile}: {one(piles[1])}"


def _top_down_chain(rng: random.Random, piles: Sequence[Pile], w: _Words) -> str:
    link = rng.choice((" on ", " on top of "))
    chains = [link.join(reversed(p)) for p in piles]
    text = f"on the tray in front of the {w.human}, make a {w.pile} of {chains[0]}"
    if len(piles) > 1:
        text += f" and a second {w.pile} of {chains[1]}"
    return text


def _top_down_list(rng: random.Random, piles: Sequence[Pile], w: _Words) -> str:
    lists = [", ".join(reversed(p)) for p in piles]
    if len(piles) == 1:
        return f"stack these blocks on the tray for the {w.human}, from top to bottom: {lists[0]}"
    return (
        f"make two {w.pile}s on the tray for the {w.human}. {w.pile.capitalize()} one, from top "
        f"to bottom: {lists[0]}. {w.pile.capitalize()} two, from top to bottom: {lists[1]}."
    )


def _with_ends(rng: random.Random, piles: Sequence[Pile], w: _Words) -> str:
    def one(pile: Pile) -> str:
        if len(pile) == 1:
            return f"of just the {pile[0]} block"
        middle = "".join(f", then {c}" for c in pile[1:-1])
        return f"with {pile[0]} at the bottom{middle} and {pile[-1]} on top"

    verb = rng.choice(("make", "build"))
    text = f"{verb} a {w.pile} {one(piles[0])}, on the tray in front of the {w.human}"
    if len(piles) > 1:
        text += f"; next to it, a second {w.pile} {one(piles[1])}"
    return text


_STYLES = (_paper, _bottom_up_list, _step_by_step, _top_down_chain, _top_down_list, _with_ends)
