"""The points every NICOL table has, whoever made the scene: hand origins and handover points."""

from __future__ import annotations

from llmmap.scene.model import Cell, PointKind, Position, ScenePoint, nicol_cell

HANDOVER_POSITIONS = (Position(x=0.56, y=0.07), Position(x=0.56, y=-0.07))


def hand_origins(cell: Cell | None = None) -> tuple[ScenePoint, ...]:
    """Where each hand rests: its mount; no object is put down or picked up there."""
    return tuple(
        ScenePoint(
            name=f"{hand.name}_origin",
            kind=PointKind.HAND_ORIGIN,
            label=f"the resting point of the {hand.name} hand",
            position=hand.mount,
            accessible=False,
            releasable=False,
        )
        for hand in (cell or nicol_cell()).hands
    )


def handover_points(releasable: bool) -> tuple[ScenePoint, ...]:
    return tuple(
        ScenePoint(
            name=f"handover_{i}",
            kind=PointKind.HANDOVER,
            label=f"handover point {i} in the middle of the table",
            position=pos,
            releasable=releasable,
        )
        for i, pos in enumerate(HANDOVER_POSITIONS, start=1)
    )
