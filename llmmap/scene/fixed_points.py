"""The points every NICOL table has, whoever made the scene: hand origins and handover points."""

from __future__ import annotations

from collections.abc import Sequence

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


def handover_points(
    releasable: bool, places: Sequence[tuple[Position, str]] | None = None
) -> tuple[ScenePoint, ...]:
    """handover_1, handover_2, ... at these places (a position and where it is, in words);
    by default NICOL's two in the middle of the table."""
    places = places or [(pos, "the middle of the table") for pos in HANDOVER_POSITIONS]
    return tuple(
        ScenePoint(
            name=f"handover_{i}",
            kind=PointKind.HANDOVER,
            label=f"handover point {i} in {where}",
            position=pos,
            releasable=releasable,
        )
        for i, (pos, where) in enumerate(places, start=1)
    )
