"""ServeWater: pour the blue cup into the yellow one, store the blue cup, serve the yellow one."""

from __future__ import annotations

import random

from llmmap.pddl.model import Atom
from llmmap.pddl.writer import goal_to_pddl
from llmmap.scene.camera import bbox_for
from llmmap.scene.model import Area, Frozen, PointKind, Scene, SceneObject, ScenePoint
from llmmap.tasks.common import (
    HUMAN_WORDS,
    TABLE_Z,
    Placer,
    fixed_spots,
    hand_origins,
    handover_points,
    human_in_front_of,
    make_object,
    pick_variant,
    serve_point,
)
from llmmap.tasks.model import ServeWaterTarget, Task

FAMILY = "servewater"
DESCRIPTION = (
    "pour the water of the blue cup into the yellow cup, put the blue cup on the store point "
    "of the brown box and hand the yellow cup to the human"
)
CUP_SIZE = 0.07
BOX_SIZE = 0.12
BOX_HEIGHT = 0.1


class Layout(Frozen):
    blue: Area
    yellow: Area
    box: Area

    @property
    def label(self) -> str:
        return f"blue cup {self.blue.value}, yellow cup {self.yellow.value}, box {self.box.value}"


_L, _R = Area.LEFT, Area.RIGHT
VARIANTS = tuple(
    Layout(blue=blue, yellow=yellow, box=box)
    for blue, yellow in ((_L, _R), (_R, _L), (_L, _L), (_R, _R))
    for box in (_L, _R)
)

# {src}/{tgt} are the cup colours, {cup} a word for cup, {human} one for the person.
TEMPLATES = (
    "pour the water from the {src} {cup} into the {tgt} {cup}, {put} the {src} {cup} back on "
    "the box and hand the {tgt} {cup} to the {human}",
    "fill the {tgt} {cup} with the water from the {src} one, then {put} the {src} {cup} on the "
    "store point of the brown box and serve the {tgt} {cup} to the {human}",
    "please serve water to the {human} in the {tgt} {cup}: pour it from the {src} {cup}, and "
    "put the {src} {cup} away on the brown box",
    "{put} the {src} {cup} back on the brown box after pouring its water into the {tgt} {cup}, "
    "then give the {tgt} {cup} to the {human}",
    "pour the {src} {cup} into the {tgt} {cup}, bring the {tgt} {cup} to the {human} and {put} "
    "the {src} {cup} onto the box",
    "the {human} wants water in the {tgt} {cup}. Pour it over from the {src} {cup}, store the "
    "{src} {cup} on the brown box and keep holding the {tgt} {cup} out for the {human}",
)


def goal(source: str, target: str, store: str, serve: str) -> tuple[Atom, ...]:
    """Water in the target cup, the source cup let go on the store point, the target served."""
    return (
        Atom("has_water", (target,)),
        Atom("object_at_point", (source, store)),
        Atom("is_free", (source,)),
        Atom("object_at_point", (target, serve)),
    )


def make_cups(placer: Placer, blue: Area, yellow: Area) -> tuple[SceneObject, ...]:
    """The blue cup, full of water, and the empty yellow one, placed in these areas."""
    return tuple(
        make_object(
            f"{color}_cup",
            "cup",
            placer.place(area, CUP_SIZE),
            CUP_SIZE,
            color=color,
            container=True,
            has_water=color == "blue",
        )
        for color, area in (("blue", blue), ("yellow", yellow))
    )


def generate(seed: int) -> Task:
    rng = random.Random(seed)
    layout = pick_variant(VARIANTS, seed)
    human = human_in_front_of(rng, rng.choice(list(Area)))
    placer = Placer(rng, fixed_spots())
    box = placer.place(layout.box, BOX_SIZE)
    store = ScenePoint(
        name="store_point",
        kind=PointKind.STORE,
        label="the store point on the brown box",
        position=box.model_copy(update={"z": TABLE_Z + BOX_HEIGHT}),
        bbox=bbox_for(box, BOX_SIZE),
    )
    serve = serve_point(human)
    cups = make_cups(placer, layout.blue, layout.yellow)
    scene = Scene(
        objects=cups,
        points=(*hand_origins(), store, serve, *handover_points(releasable=True)),
        human=human,
    )
    target = ServeWaterTarget(
        source_cup="blue_cup",
        target_cup="yellow_cup",
        store_point=store.name,
        serve_point=serve.name,
    )
    instruction = rng.choice(TEMPLATES).format(
        src="blue",
        tgt="yellow",
        cup=rng.choice(("cup", "mug")),
        put=rng.choice(("put", "place", "set")),
        human=rng.choice(HUMAN_WORDS),
    )
    atoms = goal(target.source_cup, target.target_cup, target.store_point, target.serve_point)
    return Task(
        family=FAMILY,
        seed=seed,
        variant=layout.label,
        scene=scene,
        instruction=instruction,
        goal_pddl=goal_to_pddl(atoms),
        target=target,
    )
