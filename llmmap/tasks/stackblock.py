"""StackBlock: stack the chosen blocks into one or two piles on the tray in front of the human."""

from __future__ import annotations

import random
from collections.abc import Callable, Sequence

from llmmap.errors import InputError
from llmmap.pddl.model import Atom
from llmmap.pddl.writer import goal_to_pddl
from llmmap.scene.model import Frozen, Scene
from llmmap.tasks.common import (
    HUMAN_WORDS,
    NICOL,
    CellGeometry,
    Placer,
    fixed_spots,
    human_in_front_of,
    make_object,
    oxford_join,
    pick_variant,
    tray_before,
)
from llmmap.tasks.model import StackBlockTarget, Task

PALETTE = ("red", "yellow", "purple", "black", "green", "blue", "orange", "white", "pink", "brown")
PAPER_SHAPES = {4: ((2, 2), (3, 1), (4, 0)), 5: ((2, 3), (4, 1), (5, 0))}
BLOCK_COUNTS = range(4, 11)  # the stackblock-N families
MAX_PILES = 2  # the instructions say one pile or two


def even_piles(n_blocks: int, piles: int = 2) -> tuple[int, ...]:
    """n blocks in `piles` piles as even as can be, the bigger first: 8 in 2 is (4, 4)."""
    return tuple(n_blocks // piles + (i < n_blocks % piles) for i in range(piles))


def family_shapes(n_blocks: int) -> tuple[tuple[int, ...], ...]:
    """The pile shapes of stackblock-N: the paper's for 4 and 5; beyond, as the paper's
    pattern goes (two even piles, all but one block in one pile, a single pile)."""
    if n_blocks in PAPER_SHAPES:
        return PAPER_SHAPES[n_blocks]
    return (even_piles(n_blocks), (n_blocks - 1, 1), (n_blocks, 0))


SHAPES = {n: family_shapes(n) for n in BLOCK_COUNTS}
BLOCK_SIZE = 0.05
NUMBER = ("zero", "one", "two", "three", "four", "five", "six", "seven", "eight", "nine", "ten")

Pile = tuple[str, ...]  # colours, bottom first


class Layout(Frozen):
    shape: tuple[int, ...]  # pile sizes as the paper writes them: (4, 0) is one pile of four
    human: str  # the area the person stands in front of

    @property
    def label(self) -> str:
        where = self.human.removesuffix("_area").replace("_", " ")  # NICOL: left, overlap, right
        return f"piles ({', '.join(map(str, self.shape))}), human {where}"


def layouts(shapes: Sequence[tuple[int, ...]], geometry: CellGeometry) -> tuple[Layout, ...]:
    """Every shape with the person in front of every area of the cell."""
    return tuple(Layout(shape=s, human=a) for s in shapes for a in geometry.cell.area_names)


def description(n_blocks: int) -> str:
    shapes = " or ".join(str(s) for s in SHAPES[n_blocks])
    return f"stack {n_blocks} blocks into piles {shapes} on the tray in front of the human"


FAMILY_FORMS = (
    "stackblock-NxK: N blocks in K piles (1 or 2) as even as can be; stackblock-A+B: piles of "
    "A and B blocks (1 to 10 blocks in all)"
)


def goal(piles: Sequence[Sequence[str]], tray: str) -> tuple[Atom, ...]:
    """Each pile: bottom on the tray, each block on the one below, the top free (not held)."""
    atoms: list[Atom] = []
    for pile in piles:
        atoms.append(Atom("object_at_point", (pile[0], tray)))
        atoms += [Atom("on", (upper, lower)) for lower, upper in zip(pile, pile[1:], strict=False)]
        atoms.append(Atom("is_free", (pile[-1],)))
    return tuple(atoms)


def family_generator(n_blocks: int) -> Callable[..., Task]:
    """Return the generator of stackblock-N: its pile shapes × the cell's human areas."""

    def generate(seed: int, geometry: CellGeometry = NICOL) -> Task:
        layout = pick_variant(layouts(SHAPES[n_blocks], geometry), seed)
        return _generate(seed, f"stackblock-{n_blocks}", layout, geometry)

    return generate


def stackblock_task(
    seed: int,
    n_blocks: int,
    piles_shape: Sequence[int] | None = None,
    geometry: CellGeometry = NICOL,
) -> Task:
    """Return a task with any number of blocks, by default in two piles as even as can be.

    Its family names the shape, so `generate(task.family, task.seed)` makes it again:
    stackblock-8x2 for two even piles of 8, stackblock-5+3 for piles of 5 and 3."""
    if not 1 <= n_blocks <= len(PALETTE):
        raise InputError(f"StackBlock takes 1 to {len(PALETTE)} blocks, got {n_blocks}")
    shape = tuple(piles_shape) if piles_shape is not None else even_piles(n_blocks)
    if any(s < 0 for s in shape) or sum(shape) != n_blocks or not any(shape):
        raise InputError(f"pile sizes {shape} do not add up to {n_blocks} blocks")
    piles = [s for s in shape if s]
    if len(piles) > MAX_PILES:
        raise InputError(f"StackBlock makes one pile or two, not {len(piles)}")
    if piles_shape is None:
        family = f"stackblock-{n_blocks}x{len(piles)}"
    else:
        family = "stackblock-" + "+".join(map(str, piles))
    layout = pick_variant(layouts((shape,), geometry), seed)
    return _generate(seed, family, layout, geometry)


def _generate(seed: int, family: str, layout: Layout, geometry: CellGeometry) -> Task:
    rng = random.Random(seed)
    sizes = [s for s in layout.shape if s > 0]
    colors = rng.sample(PALETTE, sum(sizes))
    piles: list[Pile] = []
    for size in sizes:
        piles.append(tuple(colors[:size]))
        colors = colors[size:]
    blocks = [c for pile in piles for c in pile]
    # Every area gets a block when there are enough, so every hand and overlap take part.
    names = geometry.cell.area_names
    areas = [*names[: len(blocks)]] + [rng.choice(names) for _ in blocks[len(names) :]]
    rng.shuffle(areas)
    human = human_in_front_of(rng, layout.human, geometry)
    placer = Placer(rng, fixed_spots(geometry), geometry)
    objects = tuple(
        make_object(
            f"{c}_block", "block", placer.place(area, BLOCK_SIZE), BLOCK_SIZE, geometry, color=c
        )
        for c, area in zip(blocks, areas, strict=True)
    )
    tray = tray_before(human, geometry)
    scene = Scene(
        objects=objects,
        points=(*geometry.hand_origins(), *geometry.handover_points(releasable=True), tray),
        human=human,
        **geometry.scene_fields(),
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
