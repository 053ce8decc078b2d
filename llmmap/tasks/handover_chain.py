"""Handover-chain: carry one thing from one end of the table to a mat at the other end.

No hand reaches both ends, so it changes hands in every shared area on the way: once on
NICOL, twice on three-arm, three times on dual-nicol."""

from __future__ import annotations

import random

from llmmap.pddl.model import Atom
from llmmap.pddl.writer import goal_to_pddl
from llmmap.scene.model import Frozen, PointKind, Scene, ScenePoint
from llmmap.tasks.common import (
    NICOL,
    CellGeometry,
    Placer,
    fixed_spots,
    human_in_front_of,
    make_object,
    pick_variant,
)
from llmmap.tasks.model import Move, RearrangeTarget, Task

FAMILY = "handover-chain"
DESCRIPTION = (
    "carry a block or a cup from one end of the table to a mat at the other end, through "
    "every handover on the way (any cell)"
)
SIZES = {"block": 0.05, "cup": 0.07}
COLOURS = {"block": ("red", "green", "black", "white"), "cup": ("yellow", "blue", "pink")}
MATS = (("cork_mat", "the cork mat"), ("rubber_mat", "the rubber mat"))
MAT_SIZE = 0.1
END_WORDS = {True: "left", False: "right"}


class Layout(Frozen):
    kind: str  # block or cup
    leftward: bool  # from the right end to the left end

    @property
    def label(self) -> str:
        start, end = END_WORDS[not self.leftward], END_WORDS[self.leftward]
        return f"a {self.kind}, {start} end to {end} end"


VARIANTS = tuple(Layout(kind=k, leftward=w) for k in SIZES for w in (False, True))

# {thing}: "the red block"; {mat}: "the cork mat".
TEMPLATES = (
    "put {thing} on {mat}",
    "move {thing} to {mat}",
    "bring {thing} over to {mat}",
    "{thing} goes on {mat}, please",
    "I need {thing} on {mat}",
    "please move {thing} over to {mat}",
)


def goal(thing: str, mat: str) -> tuple[Atom, ...]:
    """The thing lies on the mat, let go."""
    return (Atom("object_at_point", (thing, mat)), Atom("is_free", (thing,)))


def generate(seed: int, geometry: CellGeometry = NICOL) -> Task:
    rng = random.Random(seed)
    layout = pick_variant(VARIANTS, seed)
    areas = geometry.cell.area_names
    start, end = (areas[-1], areas[0]) if layout.leftward else (areas[0], areas[-1])
    colour = rng.choice(COLOURS[layout.kind])
    mat_name, mat_said = rng.choice(MATS)
    placer = Placer(rng, fixed_spots(geometry), geometry)
    at = placer.place(end, MAT_SIZE)
    end_word = END_WORDS[layout.leftward]
    mat = ScenePoint(
        name=mat_name,
        kind=PointKind.TRAY,
        label=f"{mat_said} at the {end_word} end of the table",
        position=at,
        bbox=geometry.bbox(at, MAT_SIZE),
    )
    size = SIZES[layout.kind]
    thing = make_object(
        f"{colour}_{layout.kind}",
        layout.kind,
        placer.place(start, size),
        size,
        geometry,
        color=colour,
        container=layout.kind == "cup",
    )
    human = human_in_front_of(rng, rng.choice(areas), geometry)
    scene = Scene(
        objects=(thing,),
        points=(*geometry.hand_origins(), *geometry.handover_points(releasable=True), mat),
        human=human,
        **geometry.scene_fields(),
    )
    said = f"the {colour} {rng.choice(('cup', 'mug')) if layout.kind == 'cup' else 'block'}"
    instruction = rng.choice(TEMPLATES).format(thing=said, mat=mat_said)
    return Task(
        family=FAMILY,
        seed=seed,
        variant=layout.label,
        scene=scene,
        instruction=instruction[0].upper() + instruction[1:],
        goal_pddl=goal_to_pddl(goal(thing.name, mat.name)),
        target=RearrangeTarget(moves=(Move(object=thing.name, point=mat.name),)),
    )
