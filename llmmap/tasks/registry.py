"""The task families by name, each a seeded generator of tasks, on any shipped cell it fits."""

from __future__ import annotations

import re
from collections.abc import Callable
from functools import cache

from llmmap.errors import InputError
from llmmap.scene.cells import DEFAULT_CELL
from llmmap.scene.model import Frozen
from llmmap.tasks import (
    handover_chain,
    rearrange,
    serve_both,
    servefruit,
    servefruit_far,
    servewater,
    stack_and_serve,
    stackblock,
)
from llmmap.tasks.common import NICOL, CellGeometry
from llmmap.tasks.model import Task
from llmmap.tasks.stackblock import stackblock_task

__all__ = [
    "FAMILIES",
    "PAPER_FAMILIES",
    "FamilySpec",
    "family_spec",
    "generate",
    "stackblock_task",
]


class FamilySpec(Frozen):
    description: str
    generate: Callable[[int], Task]  # on the NICOL cell
    on_cell: Callable[[int, CellGeometry], Task] | None = None  # None: laid out for NICOL only

    @property
    def any_cell(self) -> bool:
        return self.on_cell is not None


def _nicol_only(family) -> FamilySpec:
    return FamilySpec(description=family.DESCRIPTION, generate=family.generate)


def _any_cell(description: str, generate: Callable[..., Task]) -> FamilySpec:
    return FamilySpec(description=description, generate=generate, on_cell=generate)


FAMILIES: dict[str, FamilySpec] = {
    servewater.FAMILY: _nicol_only(servewater),
    servefruit.FAMILY: _nicol_only(servefruit),
    **{
        f"stackblock-{n}": _any_cell(stackblock.description(n), stackblock.family_generator(n))
        for n in stackblock.SHAPES
    },
    # Beyond the paper: skills mixed in one scene.
    **{family.FAMILY: _nicol_only(family) for family in (rearrange, serve_both, stack_and_serve)},
    # Beyond the paper: any cell, however many hands.
    **{
        family.FAMILY: _any_cell(family.DESCRIPTION, family.generate)
        for family in (handover_chain, servefruit_far)
    },
}
PAPER_FAMILIES = ("servewater", "servefruit", "stackblock-4", "stackblock-5")
_EVEN_PILES = re.compile(r"stackblock-(\d+)x(\d+)")
_GIVEN_PILES = re.compile(r"stackblock-(\d+(?:\+\d+)+)")


@cache
def _stackblock_form(family: str) -> FamilySpec | None:
    """stackblock-NxK (K even piles) or stackblock-A+B (the piles given), or None."""
    if m := _EVEN_PILES.fullmatch(family):
        n, piles = int(m[1]), int(m[2])
        if not 1 <= piles <= n:
            raise InputError(f"{family}: {n} blocks cannot make {piles} piles")
        shape = stackblock.even_piles(n, piles)
    elif m := _GIVEN_PILES.fullmatch(family):
        shape = tuple(int(s) for s in m[1].split("+"))
    else:
        return None

    def generate(seed: int, geometry: CellGeometry = NICOL) -> Task:
        task = stackblock_task(seed, sum(shape), shape, geometry)
        return task.model_copy(update={"family": family})

    stackblock_task(0, sum(shape), shape)  # a shape it cannot make fails now, in one line
    return _any_cell(f"stack {sum(shape)} blocks into piles {shape}", generate)


def is_stackblock_form(family: str) -> bool:
    return bool(_EVEN_PILES.fullmatch(family) or _GIVEN_PILES.fullmatch(family))


def family_spec(family: str) -> FamilySpec:
    """The family of this name; InputError naming the known ones otherwise."""
    spec = FAMILIES.get(family) or _stackblock_form(family)
    if spec is None:
        raise InputError(
            f"unknown task family {family!r}; known families: {', '.join(FAMILIES)} (and "
            "stackblock-NxK, stackblock-A+B)"
        )
    return spec


def generate(family: str, seed: int, cell: str = DEFAULT_CELL) -> Task:
    """Return the family's task for this seed on this shipped cell; the same seed always
    gives the same task.  A family laid out for NICOL only is refused on another cell."""
    spec = family_spec(family)
    if cell == DEFAULT_CELL:
        return spec.generate(seed)
    geometry = CellGeometry.of(cell)  # an unknown cell names the known ones
    if spec.on_cell is None:
        anywhere = [name for name, s in FAMILIES.items() if s.any_cell]
        raise InputError(
            f"family {family!r} is laid out for the nicol cell only; on {cell!r} generate one of "
            f"{', '.join(anywhere)}"
        )
    return spec.on_cell(seed, geometry)
