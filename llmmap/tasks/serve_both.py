"""Serve-both: water and fruit in one scene.  The fruit goes into the bowl and the blue cup's
water into the yellow cup; then either the yellow cup or the bowl (with both hands) is served."""

from __future__ import annotations

import random

from llmmap.pddl.model import Atom
from llmmap.pddl.writer import goal_to_pddl
from llmmap.scene.model import Area, Frozen, Scene
from llmmap.tasks import servefruit, servewater
from llmmap.tasks.common import (
    HUMAN_WORDS,
    Placer,
    fixed_spots,
    hand_origins,
    handover_points,
    human_in_front_of,
    pick_variant,
    serve_point,
)
from llmmap.tasks.model import ServeBothTarget, Task

FAMILY = "serve-both"
DESCRIPTION = (
    "put the apple and the banana in the bowl and pour the blue cup into the yellow cup; then "
    "hand the human either the yellow cup or the bowl (with both hands)"
)


class Layout(Frozen):
    served: str  # "cup" or "bowl"
    fruit: Area
    bowl: Area
    blue: Area
    yellow: Area

    @property
    def label(self) -> str:
        return (
            f"serve the {self.served}, fruit {self.fruit.value}, bowl {self.bowl.value}, "
            f"cups {self.blue.value}/{self.yellow.value}"
        )


_L, _R = Area.LEFT, Area.RIGHT
VARIANTS = tuple(
    Layout(served=served, fruit=fruit, bowl=bowl, blue=blue, yellow=yellow)
    for served in ("cup", "bowl")
    for fruit, bowl in ((_L, _R), (_R, _L))
    for blue, yellow in ((_L, _L), (_R, _L))
)

# {f1}/{f2}: the fruits in the order the sentence names them; {human}: a word for the person.
SERVE_CUP = (
    "put the {f1} and the {f2} in the bowl, pour the water from the blue cup into the yellow cup "
    "and hand the yellow cup to the {human}",
    "first drop the {f1} and the {f2} into the bowl; then pour the blue cup into the yellow cup "
    "and serve the yellow cup to the {human}",
    "serve the {human} a drink in the yellow cup, poured from the blue cup, and put the fruit in "
    "the bowl",
    "fill the bowl with the {f1} and the {f2}, empty the blue cup into the yellow cup, then give "
    "the yellow cup to the {human}",
    "the {human} is thirsty: fill the yellow cup from the blue one and bring the yellow cup over. "
    "Also place both fruits into the bowl.",
    "the {f1} and the {f2} belong in the bowl; pour the blue cup's water into the yellow cup, and "
    "hold the yellow cup out for the {human}",
)
SERVE_BOWL = (
    "pour the water from the blue cup into the yellow cup, put the {f1} and the {f2} in the bowl "
    "and serve the bowl to the {human} with both hands",
    "fill the yellow cup with the blue cup's water, then put both fruits in the bowl and hand the "
    "bowl to the {human}",
    "first pour the blue cup into the yellow cup; then put the {f1} and the {f2} in the bowl, and "
    "bring the bowl to the {human}",
    "serve the {human} the bowl with the {f1} and the {f2} in it, holding it with both hands, and "
    "pour the water of the blue cup into the yellow cup",
    "put the fruit into the bowl and give the bowl to the {human}, after filling the yellow cup "
    "from the blue cup",
    "the {human} would like the fruit in the bowl: drop the {f1} and the {f2} in it and lift it "
    "up to the {human} with both hands. Also pour the blue cup into the yellow cup.",
)


def goal(target: ServeBothTarget, bulky_served: bool) -> tuple[Atom, ...]:
    """Water in the target cup, the fruit in the bowl, the served thing at the serve point."""
    atoms = [
        Atom("has_water", (target.target_cup,)),
        *(Atom("on", (f, target.bowl)) for f in sorted(target.fruits)),
        Atom("object_at_point", (target.served, target.serve_point)),
    ]
    if bulky_served:
        atoms += [Atom("lifting", (target.served, hand)) for hand in ("left", "right")]
    return tuple(atoms)


def generate(seed: int) -> Task:
    rng = random.Random(seed)
    layout = pick_variant(VARIANTS, seed)
    # The bowl is served with both hands, which only meet in the overlap area.
    human_area = Area.OVERLAP if layout.served == "bowl" else rng.choice(list(Area))
    human = human_in_front_of(rng, human_area)
    placer = Placer(rng, [*fixed_spots(), (servefruit.TABLE_CENTRE, servefruit.BOWL_SIZE)])
    bowl = servefruit.make_bowl(placer, layout.bowl)
    fruit = servefruit.make_fruit(placer, layout.fruit, layout.fruit)
    cups = servewater.make_cups(placer, layout.blue, layout.yellow)
    serve = serve_point(human)
    scene = Scene(
        objects=(*fruit, bowl, *cups),
        points=(*hand_origins(), serve, *handover_points(releasable=True)),
        human=human,
    )
    served = bowl.name if layout.served == "bowl" else "yellow_cup"
    target = ServeBothTarget(
        source_cup="blue_cup",
        target_cup="yellow_cup",
        fruits=("apple", "banana"),
        bowl=bowl.name,
        served=served,
        serve_point=serve.name,
    )
    f1, f2 = rng.sample(target.fruits, 2)
    templates = SERVE_BOWL if layout.served == "bowl" else SERVE_CUP
    instruction = rng.choice(templates).format(f1=f1, f2=f2, human=rng.choice(HUMAN_WORDS))
    return Task(
        family=FAMILY,
        seed=seed,
        variant=layout.label,
        scene=scene,
        instruction=instruction,
        goal_pddl=goal_to_pddl(goal(target, bulky_served=layout.served == "bowl")),
        target=target,
    )
