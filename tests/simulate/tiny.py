"""A one-block task and plans for it: small enough to simulate in a few seconds."""

from __future__ import annotations

from llmmap.plan.model import ParallelPlan, PlanAction
from llmmap.scene.model import Human, PointKind, Position, Scene, SceneObject, ScenePoint
from llmmap.tasks.common import hand_origins
from llmmap.tasks.model import StackBlockTarget, Task


def one_block_task(ledge: bool = False) -> Task:
    """A red block in the right area and a tray in front of the human; with `ledge`, also a
    point just past the table's right edge, where a released block falls to the floor."""
    points = [
        *hand_origins(),
        ScenePoint(
            name="tray",
            kind=PointKind.TRAY,
            label="the tray",
            position=Position(x=0.8, y=-0.35, z=0.84),
        ),
    ]
    if ledge:
        points.append(
            ScenePoint(
                name="ledge",
                kind=PointKind.HANDOVER,
                label="just past the table's edge",
                position=Position(x=0.6, y=-0.86),
            )
        )
    block = SceneObject(
        name="red_block", kind="block", color="red", position=Position(x=0.55, y=-0.4)
    )
    scene = Scene(
        objects=(block,), points=tuple(points), human=Human(position=Position(x=1.25, y=-0.4))
    )
    return Task(
        family="stackblock-1",
        seed=0,
        variant="one block",
        scene=scene,
        instruction="put the red block on the tray",
        goal_pddl="(and (object_at_point red_block tray))",
        target=StackBlockTarget(piles=(("red_block",),), tray="tray"),
    )


def carry_plan(to: str = "tray") -> ParallelPlan:
    """Grasp the block with the right hand, carry it to `to` and let go."""
    hand = ("right",)
    steps = (
        (
            PlanAction(
                action="grasp",
                args=("right", "red_block", "red_block_spot", "right_area"),
                hands=hand,
            ),
        ),
        (
            PlanAction(
                action="move_to",
                args=("right", "red_block", "red_block_spot", "right_area", to, "right_area"),
                hands=hand,
            ),
        ),
        (PlanAction(action="release", args=("right", "red_block", to, "right_area"), hands=hand),),
    )
    return ParallelPlan(makespan=3, steps=steps, order=((0, 1), (1, 2)))
