"""ServeFruit with the bowl far from the human: the fruit goes into the bowl, which starts at
the end of the table farthest from the person, is pushed from hand to hand towards them and
is served with the two hands that reach the area in front of them (any cell).

On NICOL the person stands before the overlap, the one area both hands reach, and the bowl
starts in the left or the right area, as in ServeFruit; on a longer cell it crosses areas."""

from __future__ import annotations

import random

from llmmap.pddl.writer import goal_to_pddl
from llmmap.scene.model import Frozen, PointKind, Position, Scene, ScenePoint
from llmmap.tasks import servefruit
from llmmap.tasks.common import (
    NICOL,
    CellGeometry,
    Placer,
    fixed_spots,
    human_in_front_of,
    pick_variant,
    serve_point,
)
from llmmap.tasks.model import ServeFruitTarget, Task

FAMILY = "servefruit-far"
DESCRIPTION = (
    "put the apple and the banana in the bowl, which starts at the far end of the table from "
    "the human, push it over and serve it with the two hands before the human (any cell)"
)
STOP_X = servefruit.TABLE_CENTRE.x  # where the bowl is pushed to in each area on its way


def _short(area: str) -> str:
    return area.removesuffix("_area").replace("_", " ")


class Layout(Frozen):
    human: str  # an area two hands reach
    bowl: str  # an end area, the farthest from the human's

    @property
    def label(self) -> str:
        return f"human {_short(self.human)}, bowl {_short(self.bowl)}"


def variants(geometry: CellGeometry) -> tuple[Layout, ...]:
    """The person before each area two hands reach, the bowl at the end farthest from it
    (either end when both are as far)."""
    names = geometry.cell.area_names
    layouts = []
    for human in geometry.shared_areas:
        i = names.index(human)
        far = max(i, len(names) - 1 - i)
        ends = [e for e in (0, len(names) - 1) if abs(e - i) == far]
        layouts += [Layout(human=human, bowl=names[e]) for e in ends]
    return tuple(layouts)


def _stops(geometry: CellGeometry, layout: Layout) -> tuple[ScenePoint, ...]:
    """A point to push the bowl to in every area after its own, up to the human's."""
    names = geometry.cell.area_names
    i, j = names.index(layout.bowl), names.index(layout.human)
    step = 1 if j > i else -1
    return tuple(
        ScenePoint(
            name=f"bowl_stop_{k}",
            kind=PointKind.HANDOVER,
            label=f"where the bowl is pushed to in {geometry.where(area)}",
            position=Position(x=STOP_X, y=geometry.centre_y(area)),
        )
        for k, area in enumerate(names[i + step : j + step : step], start=1)
    )


def generate(seed: int, geometry: CellGeometry = NICOL) -> Task:
    rng = random.Random(seed)
    layout = pick_variant(variants(geometry), seed)
    human = human_in_front_of(rng, layout.human, geometry)
    stops = _stops(geometry, layout)
    taken = [*fixed_spots(geometry), *((s.position, servefruit.BOWL_SIZE) for s in stops)]
    placer = Placer(rng, taken, geometry)
    bowl = servefruit.make_bowl(placer, layout.bowl, geometry)
    names = geometry.cell.area_names
    fruit = servefruit.make_fruit(placer, rng.choice(names), rng.choice(names), geometry)
    serve = serve_point(human)
    points = (
        *geometry.hand_origins(),
        serve,
        *geometry.handover_points(releasable=True),
        *stops,
    )
    scene = Scene(objects=(*fruit, bowl), points=points, human=human, **geometry.scene_fields())
    target = ServeFruitTarget(fruits=("apple", "banana"), bowl=bowl.name, serve_point=serve.name)
    hands = geometry.cell.hands_reaching(layout.human)[:2]
    atoms = servefruit.goal(target.fruits, target.bowl, target.serve_point, hands)
    return Task(
        family=FAMILY,
        seed=seed,
        variant=layout.label,
        scene=scene,
        instruction=servefruit.instruction(rng, target.fruits),
        goal_pddl=goal_to_pddl(atoms),
        target=target,
    )
