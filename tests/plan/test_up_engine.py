"""llmmap as a unified-planning OneshotPlanner, on problems built in Python."""

import json

import pytest

up = pytest.importorskip("unified_planning")

from unified_planning.engines import PlanGenerationResultStatus as Status  # noqa: E402
from unified_planning.plans import PlanKind  # noqa: E402
from unified_planning.shortcuts import (  # noqa: E402
    BoolType,
    Fluent,
    InstantaneousAction,
    Int,
    MinimizeActionCosts,
    Not,
    Object,
    OneshotPlanner,
    PlanValidator,
    Problem,
    UserType,
    get_environment,
)

from llmmap.plan.up_engine import register  # noqa: E402


@pytest.fixture(scope="module", autouse=True)
def _registered():
    get_environment().credits_stream = None
    register()
    register()  # twice is harmless


def _two_hands_carry_two_balls() -> Problem:
    """Two hands move two balls from room a to room b: 2 steps, 4 actions."""
    hand, ball, room = UserType("hand"), UserType("Ball"), UserType("Room")
    at = Fluent("at", BoolType(), b=ball, r=room)
    carry = Fluent("carry", BoolType(), b=ball, h=hand)
    free = Fluent("free", BoolType(), h=hand)
    pick = InstantaneousAction("pick", b=ball, r=room, h=hand)
    b, r, h = pick.parameters
    pick.add_precondition(at(b, r))
    pick.add_precondition(free(h))
    pick.add_effect(at(b, r), False)
    pick.add_effect(free(h), False)
    pick.add_effect(carry(b, h), True)
    drop = InstantaneousAction("drop", b=ball, r=room, h=hand)
    b, r, h = drop.parameters
    drop.add_precondition(carry(b, h))
    drop.add_effect(carry(b, h), False)
    drop.add_effect(free(h), True)
    drop.add_effect(at(b, r), True)
    problem = Problem("two_hands")
    for f in (at, carry, free):
        problem.add_fluent(f, default_initial_value=False)
    problem.add_actions([pick, drop])
    left, right = Object("Left", hand), Object("right", hand)
    b1, b2, a, b = Object("b1", ball), Object("b2", ball), Object("a", room), Object("b", room)
    problem.add_objects([left, right, b1, b2, a, b])
    for fact in (free(left), free(right), at(b1, a), at(b2, a)):
        problem.set_initial_value(fact, True)
    problem.add_goal(at(b1, b))
    problem.add_goal(at(b2, b))
    return problem


def _valid(problem, plan) -> bool:
    with PlanValidator(problem_kind=problem.kind, plan_kind=PlanKind.SEQUENTIAL_PLAN) as v:
        return v.validate(problem, plan).status.name == "VALID"


def test_oneshot_planner_llmmap_returns_a_valid_sequential_plan_and_the_steps():
    problem = _two_hands_carry_two_balls()
    with OneshotPlanner(name="llmmap") as planner:
        result = planner.solve(problem, timeout=30)
    assert result.status == Status.SOLVED_SATISFICING
    assert len(result.plan.actions) == 4 and _valid(problem, result.plan)
    assert result.metrics["makespan"] == "2" and result.metrics["makespan_optimal"] == "True"
    steps = json.loads(result.metrics["steps"])
    assert [len(s) for s in steps] == [2, 2]  # both hands at once
    assert "pick(b1, a, Left)" in steps[0] or "pick(b1, a, right)" in steps[0]


def test_the_parallel_steps_come_as_a_partial_order_plan():
    problem = _two_hands_carry_two_balls()
    with OneshotPlanner(name="llmmap", params={"plan_kind": "partial-order"}) as planner:
        result = planner.solve(problem)
    plan = result.plan
    assert plan.kind == PlanKind.PARTIAL_ORDER_PLAN
    assert _valid(problem, plan.convert_to(PlanKind.SEQUENTIAL_PLAN, problem))
    assert len(plan.get_adjacency_list) == 4


def test_action_costs_are_minimised_at_the_minimal_makespan():
    problem = _two_hands_carry_two_balls()
    pick, drop = problem.action("pick"), problem.action("drop")
    problem.add_quality_metric(MinimizeActionCosts({pick: Int(2), drop: Int(3)}))
    with OneshotPlanner(name="llmmap") as planner:
        result = planner.solve(problem)
    assert result.metrics["cost"] == "10" and result.metrics["cost_minimal"] == "True"


def test_an_unsolvable_problem_and_an_unsupported_one_are_reported_as_such():
    problem = _two_hands_carry_two_balls()
    b1, a = problem.object("b1"), problem.object("a")
    problem.add_goal(problem.fluent("at")(b1, a))
    with OneshotPlanner(name="llmmap") as planner:
        assert planner.solve(problem).status == Status.UNSOLVABLE_PROVEN
    negative = _two_hands_carry_two_balls()
    at = negative.fluent("at")
    negative.add_goal(Not(at(negative.object("b1"), negative.object("a"))))
    with pytest.warns(UserWarning), OneshotPlanner(name="llmmap") as planner:
        assert planner.solve(negative).status == Status.UNSUPPORTED_PROBLEM
