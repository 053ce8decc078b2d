"""llmmap's planners as a unified-planning (UP) OneshotPlanner engine named "llmmap".

    from llmmap.plan.up_engine import register
    register()                        # once per UP environment
    with OneshotPlanner(name="llmmap") as planner:
        result = planner.solve(problem, timeout=30)

The UP problem is written as PDDL by UP's own writer, planned by `llmmap.solving.solve` (so
checked under the parallel rules) and mapped back through the writer's names.  The result's
plan is a SequentialPlan, steps in order, or with the parameter `plan_kind="partial-order"`
a PartialOrderPlan of the parallel plan's orderings, every linearisation of which is the
same plan.  The metrics say the makespan, whether it is proven minimal, and the steps.

Parameters (`OneshotPlanner(name="llmmap", params={...})`): `planner` (default "optimal",
any llmmap planner), `agent_type` (default "hand": objects of that type do one action each
per step), `plan_kind` ("sequential" or "partial-order").

UP is imported by this module, so it is loaded only when the engine is asked for.
"""

from __future__ import annotations

import json
from collections.abc import Callable
from typing import IO, Any

import unified_planning as up
from unified_planning.engines import Credits, Engine, PlanGenerationResult
from unified_planning.engines import PlanGenerationResultStatus as Status
from unified_planning.engines.mixins import OneshotPlannerMixin
from unified_planning.model import ProblemKind

from llmmap.errors import LlmmapError, PlannerTimeout, Unsolvable
from llmmap.plan.model import ParallelPlan

NAME = "llmmap"
PLAN_KINDS = ("sequential", "partial-order")

_CREDITS = Credits(
    name="llmmap",
    author="the llmmap authors",
    contact="see the project's README",
    website="see the project's README",
    license="see the project's license",
    short_description="Makespan-optimal parallel planning with clingo, for STRIPS.",
    long_description="The fewest parallel steps, proven, then the least cost or the fewest "
    "actions at that makespan; agents of one type do one action each per step.",
)


def register(environment: Any = None) -> None:
    """Make `OneshotPlanner(name="llmmap")` available in the environment (default: UP's
    global one); registering twice does nothing."""
    env = environment or up.environment.get_environment()
    if NAME not in env.factory.engines:
        env.factory.add_engine(NAME, __name__, "LlmmapEngine")


class LlmmapEngine(Engine, OneshotPlannerMixin):
    """llmmap's planner behind UP's OneshotPlanner interface."""

    def __init__(
        self, planner: str = "optimal", agent_type: str = "hand", plan_kind: str = "sequential"
    ) -> None:
        Engine.__init__(self)
        OneshotPlannerMixin.__init__(self)
        if plan_kind not in PLAN_KINDS:
            raise up.exceptions.UPUsageError(
                f"llmmap: plan_kind must be one of {', '.join(PLAN_KINDS)}, not {plan_kind!r}"
            )
        self.planner = planner
        self.agent_type = agent_type
        self.plan_kind = plan_kind

    @property
    def name(self) -> str:
        return NAME

    @staticmethod
    def get_credits(**kwargs) -> Credits | None:
        return _CREDITS

    @staticmethod
    def supported_kind() -> ProblemKind:
        """STRIPS with typing and integer action costs, what the PDDL reader takes."""
        kind = ProblemKind(version=2)
        kind.set_problem_class("ACTION_BASED")
        kind.set_typing("FLAT_TYPING")
        kind.set_typing("HIERARCHICAL_TYPING")
        kind.set_quality_metrics("ACTIONS_COST")
        kind.set_actions_cost_kind("INT_NUMBERS_IN_ACTIONS_COST")
        kind.set_actions_cost_kind("STATIC_FLUENTS_IN_ACTIONS_COST")
        return kind

    @staticmethod
    def supports(problem_kind: ProblemKind) -> bool:
        return problem_kind <= LlmmapEngine.supported_kind()

    def _solve(
        self,
        problem: up.model.AbstractProblem,
        heuristic: Callable[[Any], float | None] | None = None,
        timeout: float | None = None,
        output_stream: IO[str] | None = None,
    ) -> PlanGenerationResult:
        from llmmap.plan.planners import DEFAULT_TIMEOUT_S
        from llmmap.solving import solve

        if not self.supports(problem.kind):
            unsupported = sorted(problem.kind.features - self.supported_kind().features)
            message = "llmmap plans STRIPS with typing and action costs; not: "
            return self._failed(
                Status.UNSUPPORTED_PROBLEM, ValueError(message + ", ".join(unsupported))
            )
        writer = up.io.PDDLWriter(problem)
        try:
            plan = solve(
                writer.get_domain(),
                writer.get_problem(),
                self.planner,
                timeout if timeout is not None else DEFAULT_TIMEOUT_S,
                self._agent_type(writer),
            )
        except Unsolvable as e:
            status = Status.UNSOLVABLE_PROVEN if "not proven" not in str(e) else None
            return self._failed(status or Status.UNSOLVABLE_INCOMPLETELY, e)
        except PlannerTimeout as e:
            return self._failed(Status.TIMEOUT, e)
        except LlmmapError as e:
            return self._failed(Status.INTERNAL_ERROR, e)
        steps = [[self._instance(problem, writer, a) for a in step] for step in plan.steps]
        return PlanGenerationResult(
            Status.SOLVED_SATISFICING,
            self._up_plan(problem, steps, plan.order),
            self.name,
            metrics=_metrics(plan, steps),
        )

    def _agent_type(self, writer: Any) -> str | None:
        """The agents' type as the writer named it; None (no agents) when the problem has
        no such type."""
        problem = writer.problem
        for t in problem.user_types:
            if t.name == self.agent_type:
                return writer.get_pddl_name(t)
        return None

    def _failed(self, status: Status, error: Exception) -> PlanGenerationResult:
        log = up.engines.results.LogMessage(up.engines.results.LogLevel.ERROR, str(error))
        return PlanGenerationResult(status, None, self.name, log_messages=[log])

    @staticmethod
    def _instance(problem: Any, writer: Any, action: Any) -> Any:
        """The UP action instance of a plan action, through the PDDL writer's names."""
        args = (problem.object(writer.get_item_named(o).name) for o in action.args)
        return up.plans.ActionInstance(writer.get_item_named(action.action), tuple(args))

    def _up_plan(self, problem: Any, steps: list[list[Any]], order: Any) -> Any:
        instances = [ai for step in steps for ai in step]
        if self.plan_kind == "sequential":
            return up.plans.SequentialPlan(instances, problem.environment)
        after: dict[Any, list[Any]] = {ai: [] for ai in instances}
        for i, j in order:
            after[instances[i]].append(instances[j])
        return up.plans.PartialOrderPlan(after, problem.environment)


def _metrics(plan: ParallelPlan, steps: list[list[Any]]) -> dict[str, str]:
    stats = plan.stats
    out = {
        "makespan": str(plan.makespan),
        "makespan_optimal": str(stats.makespan_optimal),
        "actions_minimal": str(stats.actions_minimal),
        "planner_s": f"{stats.planner_s:.3f}",
        "steps": json.dumps([[str(ai) for ai in step] for step in steps]),
    }
    if stats.cost is not None:
        out.update(cost=str(stats.cost), cost_minimal=str(stats.cost_minimal))
    return out
