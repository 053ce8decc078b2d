"""The parallel plan: steps of simultaneous actions, the partial order, and how it was found."""

from __future__ import annotations

from collections.abc import Iterator
from typing import Any, Literal

from pydantic import Field, model_validator

from llmmap.scene.model import Frozen

PLAN_FORMAT = "llmmap.plan/1"


class PlanAction(Frozen):
    action: str
    args: tuple[str, ...]
    hands: tuple[str, ...]

    def __str__(self) -> str:
        return "(" + " ".join((self.action, *self.args)) + ")"


def _hands_in(action: Any) -> tuple[str, ...]:
    """The hands of an action not yet validated (a dict from JSON); () when it has none."""
    hands = action.get("hands") if isinstance(action, dict) else None
    return tuple(h for h in hands if isinstance(h, str)) if isinstance(hands, list | tuple) else ()


class PlanStats(Frozen):
    planner: str
    planner_s: float
    total_s: float = 0.0
    makespan_optimal: bool = False
    makespan_lower_bound: int = 0
    # Whether no plan of this makespan has fewer actions (proven by the optimal planners only).
    actions_minimal: bool = False
    sequential_length: int | None = None  # the sequential plan's length, where one was deordered
    # The plan's total cost, when the problem minimises it (:action-costs), and whether no
    # plan of this makespan costs less (proven by the optimal planner only).
    cost: int | None = None
    cost_minimal: bool = False
    # The step rule the planner kept (llmmap.plan.parallel): plans written before the option
    # existed followed the paper's free semantics.
    parallel: Literal["safe", "free"] = "free"


NICOL_HANDS = ("left", "right")


class ParallelPlan(Frozen):
    """`hands` are the cell's hands in its order (any names); a plan given without them has
    NICOL's when its actions use no others, else the hands its actions name, as they first act."""

    format: Literal["llmmap.plan/1"] = PLAN_FORMAT
    hands: tuple[str, ...] = NICOL_HANDS
    makespan: int
    steps: tuple[tuple[PlanAction, ...], ...]
    order: tuple[tuple[int, int], ...] = ()
    stats: PlanStats = Field(default_factory=lambda: PlanStats(planner="unknown", planner_s=0.0))

    @model_validator(mode="before")
    @classmethod
    def _hands_of_actions(cls, data: Any) -> Any:
        if not isinstance(data, dict) or "hands" in data:
            return data
        acting: list[str] = []
        for step in data.get("steps") or ():
            for action in step if isinstance(step, list | tuple) else ():
                named = action.hands if isinstance(action, PlanAction) else _hands_in(action)
                acting += [h for h in named if h not in acting]
        if set(acting) <= set(NICOL_HANDS):
            return data
        return {**data, "hands": tuple(acting)}

    @property
    def actions(self) -> tuple[PlanAction, ...]:
        """Return the actions in flattened step order, the numbering `order` uses."""
        return tuple(a for step in self.steps for a in step)

    def numbered(self) -> Iterator[tuple[int, int, PlanAction]]:
        """Yield (action number, step, action)."""
        n = 0
        for t, step in enumerate(self.steps):
            for a in step:
                yield n, t, a
                n += 1
