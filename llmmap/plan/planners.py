"""The planner registry: every planner solves a domain and problem under a deadline."""

from __future__ import annotations

from collections.abc import Callable
from importlib import import_module
from typing import Protocol

from llmmap.errors import InputError
from llmmap.pddl.model import Domain, Problem
from llmmap.plan.model import ParallelPlan
from llmmap.plan.parallel import FREE, ParallelRule

DEFAULT_TIMEOUT_S = 60.0


class Planner(Protocol):
    name: str

    def solve(
        self, domain: Domain, problem: Problem, timeout: float, rule: ParallelRule = FREE
    ) -> ParallelPlan:
        """Return a parallel plan whose steps keep `rule` (stats.parallel says which), or
        raise a PlanningError subclass."""
        ...


# name -> "module:attribute" of a zero-argument factory; modules load only when asked for,
# so that the default planner never pays for a heavy import.
_PLANNERS: dict[str, str] = {}


def register(name: str, factory_path: str) -> None:
    _PLANNERS[name] = factory_path


def planner_names() -> tuple[str, ...]:
    return tuple(_PLANNERS)


def get_planner(name: str) -> Planner:
    if name not in _PLANNERS:
        raise InputError(f"unknown planner {name!r}; choose one of: {', '.join(_PLANNERS)}")
    module, attribute = _PLANNERS[name].split(":")
    factory: Callable[[], Planner] = getattr(import_module(module), attribute)
    return factory()


# The default first: the CLI lists the planners in this order.
register("optimal", "llmmap.plan.optimal:OptimalPlanner")
register("sequential", "llmmap.plan.optimal:SequentialPlanner")
register("seq-deorder", "llmmap.plan.seq_deorder:SeqDeorderPlanner")
register("seq-deorder-bfws", "llmmap.plan.seq_deorder:BfwsDeorderPlanner")
register("fmap", "llmmap.plan.fmap:FmapPlanner")
