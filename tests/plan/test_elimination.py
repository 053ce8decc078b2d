"""Greedy action elimination: a valid plan loses the actions it does not need, and only those."""

import pytest

from llmmap.pddl.grounding import ground
from llmmap.pddl.parser import parse_problem
from llmmap.plan.elimination import drop_redundant_actions
from llmmap.plan.model import PlanStats
from llmmap.plan.parallel import ParallelRule
from llmmap.plan.partial_order import first_fault, plan_from_steps

from ..conftest import FIXTURES
from ..execute.test_executor import run

DETOUR = "(grasp left b1 b1_spot left_area)", "(move_to left b1 b1_spot left_area far left_area)"
DETOUR_STEPS = (
    DETOUR[:1],
    DETOUR[1:],
    ("(release left b1 far left_area)", "(grasp right b2 b2_spot right_area)"),
    ("(move_to right b2 b2_spot right_area hand1 overlap_area)",),
    ("(release right b2 hand1 overlap_area)",),
    ("(grasp left b2 hand1 overlap_area)", "(grasp right b3 b3_spot right_area)"),
    (
        "(move_above left b2 b1 hand1 overlap_area left_area)",
        "(move_to right b3 b3_spot right_area r1 overlap_area)",
    ),
    ("(place left b2 b1 left_area)", "(release right b3 r1 overlap_area)"),
)
# The left hand (mounted above the right along y) stacks over b1: at far, 0.5 above the right
# hand's work at y 0.1; at b1_spot, 0.2 below it.
DETOUR_Y = {"b1_spot": -0.1, "far": 0.6, "hand1": 0.3, "b2_spot": -0.4, "b3_spot": 0.1, "r1": 0.1}


@pytest.fixture
def detour_problem():
    return parse_problem((FIXTURES / "detour_three_blocks.pddl").read_text())


def steps_of(task, labelled):
    by_label = {str(a): a for a in task.actions}
    return [[by_label[label] for label in step] for step in labelled]


def labels(steps):
    return [[str(a) for a in step] for step in steps]


def rule(mode):
    return ParallelRule(mode=mode, y=DETOUR_Y, things=frozenset({"b1", "b2", "b3"}))


def test_the_detour_goes_under_free_and_the_plan_still_reaches_the_goal(domain, detour_problem):
    task = ground(domain, detour_problem)
    steps = steps_of(task, DETOUR_STEPS)
    assert first_fault(task.init, task.goal, steps, rule("free")) is None
    shorter = drop_redundant_actions(task.init, task.goal, steps, rule("free"))
    # The grasp, the move and the release of b1 are gone; the steps they alone filled too.
    assert sum(map(len, shorter)) == sum(map(len, steps)) - 3
    assert not any("b1 far" in a or "left b1" in a for step in labels(shorter) for a in step)
    assert len(shorter) == len(steps) - 2
    plan = plan_from_steps(shorter, PlanStats(planner="test", planner_s=0.0))
    assert run(domain, detour_problem, plan).success


def test_the_detour_stays_under_safe_where_it_keeps_the_arms_apart(domain, detour_problem):
    task = ground(domain, detour_problem)
    steps = steps_of(task, DETOUR_STEPS)
    assert first_fault(task.init, task.goal, steps, rule("safe")) is None
    # Without the detour, stacking over b1 at b1_spot crosses the right hand's move of b3.
    without = steps_of(task, DETOUR_STEPS[2:])
    without[0] = without[0][1:]
    fault = first_fault(task.init, task.goal, without, rule("safe")) or ""
    assert fault.startswith("step 4: the arms would cross") and "move_above left b2 b1" in fault
    assert labels(drop_redundant_actions(task.init, task.goal, steps, rule("safe"))) == labels(
        steps
    )


def test_a_plan_with_nothing_to_drop_comes_back_as_it_was(domain, handover_problem):
    task = ground(domain, handover_problem)
    steps = steps_of(
        task,
        [
            ("(grasp left b1 b1_spot left_area)", "(grasp right b2 b2_spot right_area)"),
            (
                "(move_to left b1 b1_spot left_area tray left_area)",
                "(move_to right b2 b2_spot right_area hand1 overlap_area)",
            ),
            ("(release left b1 tray left_area)", "(release right b2 hand1 overlap_area)"),
            ("(grasp left b2 hand1 overlap_area)",),
            ("(move_above left b2 b1 hand1 overlap_area left_area)",),
            ("(place left b2 b1 left_area)",),
        ],
    )
    assert drop_redundant_actions(task.init, task.goal, steps, ParallelRule()) == steps


@pytest.mark.parametrize("limit", [{"deadline": 0.0}, {"max_work": 0}])
def test_a_passed_deadline_or_no_work_returns_the_plan_unchanged(domain, detour_problem, limit):
    task = ground(domain, detour_problem)
    steps = steps_of(task, DETOUR_STEPS)
    assert drop_redundant_actions(task.init, task.goal, steps, rule("free"), **limit) == steps
