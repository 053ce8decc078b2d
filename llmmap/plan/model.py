"""The parallel plan: steps of simultaneous actions, the partial order, and how it was found."""

from __future__ import annotations

from collections.abc import Iterator
from typing import Literal

from pydantic import Field

from llmmap.scene.model import Frozen

PLAN_FORMAT = "llmmap.plan/1"


class PlanAction(Frozen):
    action: str
    args: tuple[str, ...]
    hands: tuple[str, ...]

    def __str__(self) -> str:
        return "(" + " ".join((self.action, *self.args)) + ")"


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


class ParallelPlan(Frozen):
    format: Literal["llmmap.plan/1"] = PLAN_FORMAT
    hands: tuple[str, ...] = ("left", "right")
    makespan: int
    steps: tuple[tuple[PlanAction, ...], ...]
    order: tuple[tuple[int, int], ...] = ()
    stats: PlanStats = Field(default_factory=lambda: PlanStats(planner="unknown", planner_s=0.0))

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
