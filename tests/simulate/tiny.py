"""A one-block task and plans for it: small enough to simulate in a few seconds."""

from __future__ import annotations

from llmmap.plan.model import ParallelPlan, PlanAction
from llmmap.scene.cells import ShippedCell, shipped_cell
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


def three_arm_task() -> Task:
    """The three-arm cell: a red block in the left area, a blue one in the right area, and a
    tray in the right overlap area, which only the middle and right arms reach; a handover
    point in the left overlap area, between the left and the middle arm."""
    cell = shipped_cell("three-arm")
    points = (
        *hand_origins(cell.cell),
        ScenePoint(
            name="handover_left",
            kind=PointKind.HANDOVER,
            label="the handover point on the left",
            position=Position(x=0.55, y=0.3, z=cell.table.height),
        ),
        ScenePoint(
            name="tray",
            kind=PointKind.TRAY,
            label="the tray",
            position=Position(x=0.7, y=-0.3, z=cell.table.height + 0.01),
        ),
    )
    objects = (
        SceneObject(name="red_block", kind="block", color="red", position=Position(x=0.55, y=0.7)),
        SceneObject(
            name="blue_block", kind="block", color="blue", position=Position(x=0.55, y=-0.7)
        ),
    )
    return _pile_task(
        cell,
        Scene(
            table=cell.table,
            objects=objects,
            points=points,
            human=Human(position=Position(x=1.25, y=-0.3)),
            cell=cell.cell,
        ),
        ("red_block", "blue_block"),
        "stack the blue block on the red block on the tray",
    )


def _pile_task(cell: ShippedCell, scene: Scene, pile: tuple[str, ...], instruction: str) -> Task:
    """The task of making one pile on the scene's tray, bottom first, its top block let go."""
    goal = [f"(object_at_point {pile[0]} tray)"]
    goal += [f"(on {upper} {lower})" for lower, upper in zip(pile, pile[1:], strict=False)]
    goal.append(f"(is_free {pile[-1]})")
    return Task(
        family=f"stackblock-{len(pile)}",
        seed=0,
        variant=f"a pile on the {cell.name} cell",
        scene=scene,
        instruction=instruction,
        goal_pddl=f"(and {' '.join(goal)})",
        target=StackBlockTarget(piles=(pile,), tray="tray"),
    )


def three_arm_plan() -> ParallelPlan:
    """Left takes the red block to the handover point, the middle arm takes it on to the tray,
    and the right arm puts the blue block on it: every arm grasps, moves and lets go."""

    def act(name: str, *args: str) -> PlanAction:
        return PlanAction(action=name, args=args, hands=(args[0],))

    red, blue = "red_block", "blue_block"
    steps = (
        (
            act("grasp", "left", red, "red_block_spot", "left_area"),
            act("grasp", "right", blue, "blue_block_spot", "right_area"),
        ),
        (
            act(
                "move_to",
                "left",
                red,
                "red_block_spot",
                "left_area",
                "handover_left",
                "left_overlap_area",
            ),
        ),
        (act("release", "left", red, "handover_left", "left_overlap_area"),),
        (act("grasp", "middle", red, "handover_left", "left_overlap_area"),),
        (
            act(
                "move_to",
                "middle",
                red,
                "handover_left",
                "left_overlap_area",
                "tray",
                "right_overlap_area",
            ),
        ),
        (act("release", "middle", red, "tray", "right_overlap_area"),),
        (
            act(
                "move_above",
                "right",
                blue,
                red,
                "blue_block_spot",
                "right_area",
                "right_overlap_area",
            ),
        ),
        (act("place", "right", blue, red, "right_overlap_area"),),
    )
    # Actions numbered in step order: 0 and 1 are step 1's two grasps.
    order = ((0, 2), (2, 3), (3, 4), (4, 5), (5, 6), (6, 7), (1, 7), (7, 8))
    return ParallelPlan(
        hands=("left", "middle", "right"), makespan=len(steps), steps=steps, order=order
    )


def dual_nicol_chain_task() -> Task:
    """Two NICOL robots: a red block at the left end of the long table, the tray at the right
    end, and a handover point in each area two hands share: three handovers on the way."""
    cell = shipped_cell("dual-nicol")
    height = cell.table.height
    handovers = tuple(
        ScenePoint(
            name=name,
            kind=PointKind.HANDOVER,
            label=f"the handover point in the {area}",
            position=Position(x=0.55, y=y, z=height),
        )
        for name, area, y in (
            ("handover_a", "left overlap area", 0.6),
            ("handover_b", "middle area", 0.0),
            ("handover_c", "right overlap area", -0.6),
        )
    )
    tray = ScenePoint(
        name="tray",
        kind=PointKind.TRAY,
        label="the tray",
        position=Position(x=0.7, y=-1.0, z=height + 0.01),
    )
    block = SceneObject(
        name="red_block", kind="block", color="red", position=Position(x=0.55, y=1.05)
    )
    scene = Scene(
        table=cell.table,
        objects=(block,),
        points=(*hand_origins(cell.cell), *handovers, tray),
        human=Human(position=Position(x=1.25, y=-1.0)),
        cell=cell.cell,
    )
    return _pile_task(cell, scene, ("red_block",), "put the red block on the tray")
