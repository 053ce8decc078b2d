"""A one-block task and plans for it: small enough to simulate in a few seconds."""

from __future__ import annotations

from llmmap.plan.model import ParallelPlan, PlanAction
from llmmap.scene.model import Human, PointKind, Position, Scene, SceneObject, ScenePoint
from llmmap.tasks.common import hand_origins
from llmmap.tasks.model import StackBlockTarget, Task


def one_block_task(ledge: bool = False) -> Task:
    """A red block in the right area and a tray in front of the human.  With `ledge`, also a
    green block on the left, and a point at the table's left edge with a blue block on it:
    a block let go there goes beside the blue one, past the edge, and falls."""
    points = [
        *hand_origins(),
        ScenePoint(
            name="tray",
            kind=PointKind.TRAY,
            label="the tray",
            position=Position(x=0.8, y=-0.35, z=0.84),
        ),
    ]
    objects = [
        SceneObject(name="red_block", kind="block", color="red", position=Position(x=0.55, y=-0.4))
    ]
    if ledge:
        edge = Position(x=0.6, y=0.77)
        points.append(
            ScenePoint(
                name="ledge", kind=PointKind.HANDOVER, label="the table's edge", position=edge
            )
        )
        objects += [
            SceneObject(name="blue_block", kind="block", color="blue", position=edge),
            SceneObject(
                name="green_block", kind="block", color="green", position=Position(x=0.55, y=0.4)
            ),
        ]
    scene = Scene(
        objects=tuple(objects),
        points=tuple(points),
        human=Human(position=Position(x=1.25, y=-0.4)),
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


def carry_plan(to: str = "tray", hand: str = "right", block: str = "red_block") -> ParallelPlan:
    """Grasp the block with the hand, carry it to `to` and let go."""
    hands, area = (hand,), f"{hand}_area"
    spot = f"{block}_spot"
    steps = (
        (PlanAction(action="grasp", args=(hand, block, spot, area), hands=hands),),
        (PlanAction(action="move_to", args=(hand, block, spot, area, to, area), hands=hands),),
        (PlanAction(action="release", args=(hand, block, to, area), hands=hands),),
    )
    return ParallelPlan(makespan=3, steps=steps, order=((0, 1), (1, 2)))
