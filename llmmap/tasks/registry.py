"""The task families by name, each a seeded generator of tasks."""

from __future__ import annotations

from collections.abc import Callable

from llmmap.errors import InputError
from llmmap.scene.model import Frozen
from llmmap.tasks import rearrange, serve_both, servefruit, servewater, stack_and_serve, stackblock
from llmmap.tasks.model import Task
from llmmap.tasks.stackblock import stackblock_task

__all__ = ["FAMILIES", "PAPER_FAMILIES", "FamilySpec", "generate", "stackblock_task"]


class FamilySpec(Frozen):
    description: str
    generate: Callable[[int], Task]


FAMILIES: dict[str, FamilySpec] = {
    servewater.FAMILY: FamilySpec(description=servewater.DESCRIPTION, generate=servewater.generate),
    servefruit.FAMILY: FamilySpec(description=servefruit.DESCRIPTION, generate=servefruit.generate),
    **{
        f"stackblock-{n}": FamilySpec(
            description=stackblock.description(n), generate=stackblock.family_generator(n)
        )
        for n in stackblock.SHAPES
    },
    # Beyond the paper: skills mixed in one scene.
    **{
        family.FAMILY: FamilySpec(description=family.DESCRIPTION, generate=family.generate)
        for family in (rearrange, serve_both, stack_and_serve)
    },
}
PAPER_FAMILIES = ("servewater", "servefruit", "stackblock-4", "stackblock-5")


def generate(family: str, seed: int) -> Task:
    """Return the family's task for this seed; the same seed always gives the same task."""
    spec = FAMILIES.get(family)
    if spec is None:
        raise InputError(f"unknown task family {family!r}; known families: {', '.join(FAMILIES)}")
    return spec.generate(seed)
