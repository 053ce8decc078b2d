"""ServeFruit: put the apple and the banana in the bowl and serve the bowl with both hands."""

from __future__ import annotations

import random
from collections.abc import Iterable, Sequence

from llmmap.pddl.model import Atom
from llmmap.pddl.writer import goal_to_pddl
from llmmap.scene.model import Area, Frozen, PointKind, Position, Scene, SceneObject, ScenePoint
from llmmap.tasks.common import (
    HUMAN_WORDS,
    NICOL,
    CellGeometry,
    Placer,
    fixed_spots,
    hand_origins,
    handover_points,
    human_in_front_of,
    make_object,
    pick_variant,
    serve_point,
)
from llmmap.tasks.model import ServeFruitTarget, Task

FAMILY = "servefruit"
DESCRIPTION = (
    "put the apple and the banana in the bowl, push the bowl to the middle and serve it to "
    "the human with both hands"
)
FRUIT_COLOR = {"apple": "red", "banana": "yellow"}
FRUIT_SIZE = {"apple": 0.07, "banana": 0.14}
BOWL_SIZE = 0.16


class Layout(Frozen):
    apple: Area
    banana: Area
    bowl: Area

    @property
    def label(self) -> str:
        return f"apple {self.apple.value}, banana {self.banana.value}, bowl {self.bowl.value}"


_L, _R = Area.LEFT, Area.RIGHT
VARIANTS = tuple(
    Layout(apple=apple, banana=banana, bowl=bowl)
    for apple, banana in ((_L, _L), (_R, _R), (_L, _R), (_R, _L))
    for bowl in (_L, _R)
)

# {f1}/{f2} are the fruits in the order the sentence names them.
TEMPLATES = (
    "serve the {f1} and the {f2} in the bowl to the {human}",
    "{put} the {f1} and the {f2} into the bowl and bring the bowl to the {human}",
    "the {human} would like some fruit: {put} the {f1} and the {f2} in the bowl and hand it "
    "over with both hands",
    "fill the bowl with the {f1} and the {f2}, then carry it to the {human}",
    "give the {human} the bowl with the {f1} and the {f2} in it",
    "{put} both fruits, the {f1} and the {f2}, in the red bowl and serve it to the {human}",
)


TABLE_CENTRE = Position(x=0.7, y=0.0)


def goal(
    fruits: Iterable[str], bowl: str, serve: str, hands: Sequence[str] = ("left", "right")
) -> tuple[Atom, ...]:
    """Every fruit in the bowl, the bowl held up by both hands at the serve point."""
    return (
        *(Atom("on", (f, bowl)) for f in sorted(fruits)),
        Atom("object_at_point", (bowl, serve)),
        *(Atom("lifting", (bowl, hand)) for hand in hands),
    )


def instruction(rng: random.Random, fruits: Sequence[str]) -> str:
    """One of the templates, the fruits in a random order, a random verb and word for the
    person."""
    f1, f2 = rng.sample(fruits, 2)
    return rng.choice(TEMPLATES).format(
        f1=f1, f2=f2, put=rng.choice(("put", "place", "set")), human=rng.choice(HUMAN_WORDS)
    )


def make_bowl(placer: Placer, area: Area | str, geometry: CellGeometry = NICOL) -> SceneObject:
    """The red bowl: a container, too big for one hand."""
    return make_object(
        "bowl",
        "bowl",
        placer.place(area, BOWL_SIZE),
        BOWL_SIZE,
        geometry,
        color="red",
        graspable=False,
        bulky=True,
        container=True,
    )


def make_fruit(
    placer: Placer, apple: Area | str, banana: Area | str, geometry: CellGeometry = NICOL
) -> tuple[SceneObject, ...]:
    return tuple(
        make_object(
            name,
            "fruit",
            placer.place(area, FRUIT_SIZE[name]),
            FRUIT_SIZE[name],
            geometry,
            color=FRUIT_COLOR[name],
        )
        for name, area in (("apple", apple), ("banana", banana))
    )


def generate(seed: int) -> Task:
    rng = random.Random(seed)
    layout = pick_variant(VARIANTS, seed)
    # The bowl is served with both hands, which only meet in the overlap area.
    human = human_in_front_of(rng, Area.OVERLAP)
    placer = Placer(rng, [*fixed_spots(), (TABLE_CENTRE, BOWL_SIZE)])
    bowl = make_bowl(placer, layout.bowl)
    fruit = make_fruit(placer, layout.apple, layout.banana)
    serve = serve_point(human)
    # Fruit may not be let go in the overlap except into the bowl; the bowl is pushed to
    # the table's centre, the one overlap point where something may be left.
    handovers = handover_points(releasable=False)
    centre = ScenePoint(
        name="table_centre",
        kind=PointKind.HANDOVER,
        label="the middle of the table, where the bowl is pushed to",
        position=TABLE_CENTRE,
    )
    points = (*hand_origins(), serve, *handovers, centre)
    scene = Scene(objects=(*fruit, bowl), points=points, human=human)
    target = ServeFruitTarget(fruits=("apple", "banana"), bowl=bowl.name, serve_point=serve.name)
    return Task(
        family=FAMILY,
        seed=seed,
        variant=layout.label,
        scene=scene,
        instruction=instruction(rng, target.fruits),
        goal_pddl=goal_to_pddl(goal(target.fruits, target.bowl, target.serve_point)),
        target=target,
    )
