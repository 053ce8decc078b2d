"""Each rule of the executor, shown firing on a real two-hand plan with a handover."""

import json

import pytest

from llmmap.execute.executor import execute_problem
from llmmap.pddl.parser import parse_problem
from llmmap.plan.model import ParallelPlan, PlanAction
from llmmap.plan.parallel import ParallelRule

from ..conftest import FIXTURES


@pytest.fixture
def plan() -> ParallelPlan:
    return ParallelPlan.model_validate_json(
        (FIXTURES / "handover_two_blocks.plan.json").read_text()
    )


def run(domain, problem, plan):
    return execute_problem(domain, problem, plan)


def with_steps(plan: ParallelPlan, steps) -> ParallelPlan:
    return plan.model_copy(
        update={"steps": tuple(tuple(s) for s in steps), "order": (), "makespan": len(steps)}
    )


def act(name, *args, hands):
    return PlanAction(action=name, args=args, hands=hands)


def test_valid_plan_reaches_the_goal(domain, handover_problem, plan):
    report = run(domain, handover_problem, plan)
    assert report.success, report.failure
    assert report.steps_executed == 6 and report.actions_executed == 9


def test_removed_step_is_rejected_at_the_step_that_needed_it(domain, handover_problem, plan):
    steps = list(plan.steps)
    del steps[2]  # both releases
    report = run(domain, handover_problem, with_steps(plan, steps))
    assert not report.success
    assert report.failure.rule == "precondition"
    assert report.failure.step == 2 and report.failure.hand == "left"
    assert "(available left)" in report.failure.unmet


def test_swapped_steps_are_rejected(domain, handover_problem, plan):
    steps = list(plan.steps)
    steps[3], steps[4] = steps[4], steps[3]
    report = run(domain, handover_problem, with_steps(plan, steps))
    assert not report.success
    assert report.failure.step == 3
    assert report.failure.action.startswith("(move_above left b2 b1")


def test_unknown_skill_and_wrong_types_are_named(domain, handover_problem, plan):
    bad = with_steps(plan, [[act("teleport", "left", "b1", hands=("left",))]])
    assert run(domain, handover_problem, bad).failure.rule == "skill"
    typed = with_steps(
        plan, [[act("grasp", "left", "b1", "left_area", "left_area", hands=("left",))]]
    )
    failure = run(domain, handover_problem, typed).failure
    assert failure.rule == "skill" and "'left_area' has type area" in failure.reason


def test_claimed_hands_must_be_the_real_ones(domain, handover_problem, plan):
    bad = with_steps(plan, [[act("grasp", "left", "b1", "b1_spot", "left_area", hands=("right",))]])
    assert run(domain, handover_problem, bad).failure.rule == "hands"


def test_a_hand_does_one_action_per_step(domain, handover_problem, plan):
    two = with_steps(
        plan,
        [
            [
                act("grasp", "left", "b1", "b1_spot", "left_area", hands=("left",)),
                act("grasp", "left", "b2", "b2_spot", "right_area", hands=("left",)),
            ]
        ],
    )
    failure = run(domain, handover_problem, two).failure
    assert failure.rule == "one-action-per-hand" and failure.hand == "left"


def test_a_joint_skill_takes_both_hands(domain, handover_problem, plan):
    joint = with_steps(
        plan,
        [
            [
                act(
                    "co_hold",
                    *("left", "right", "b1", "hand1", "overlap_area"),
                    hands=("left", "right"),
                ),
                act("grasp", "right", "b2", "b2_spot", "right_area", hands=("right",)),
            ]
        ],
    )
    failure = run(domain, handover_problem, joint).failure
    assert failure.rule == "one-action-per-hand" and failure.hand == "right"


def test_interfering_actions_cannot_share_a_step(domain, handover_problem, plan):
    steps = [list(s) for s in plan.steps[:3]]
    # Both hands reach for the block just left at the handover point.
    steps.append(
        [
            act("grasp", "left", "b2", "hand1", "overlap_area", hands=("left",)),
            act("grasp", "right", "b2", "hand1", "overlap_area", hands=("right",)),
        ]
    )
    failure = run(domain, handover_problem, with_steps(plan, steps)).failure
    assert failure.rule == "interference" and failure.step == 3
    assert "(is_free b2)" in failure.reason


def test_the_true_goal_must_hold_at_the_end(domain, handover_problem, plan):
    report = run(domain, handover_problem, with_steps(plan, plan.steps[:-1]))
    assert report.failure.rule == "goal"
    assert (
        report.failure.unmet == ("(on b2 b1)", "(is_free b2)")
        or "(on b2 b1)" in report.failure.unmet
    )


def test_order_edges_must_point_forward(domain, handover_problem, plan):
    backwards = plan.model_copy(update={"order": ((8, 0),)})
    assert run(domain, handover_problem, backwards).failure.rule == "order"


def test_plan_json_round_trips(plan):
    again = ParallelPlan.model_validate(json.loads(plan.model_dump_json()))
    assert again == plan


# arms_cross.pddl with the example: the right hand grasps at y +0.09 while the left
# hand carries b1 down to y -0.07.
CROSSING_Y = {"b1_spot": 0.30, "drop": -0.07, "b2_spot": 0.09, "tray": -0.20}
CROSSING_STEPS = [
    [act("grasp", "left", "b1", "b1_spot", "left_area", hands=("left",))],
    [
        act(
            "move_to", "left", "b1", "b1_spot", "left_area", "drop", "overlap_area", hands=("left",)
        ),
        act("grasp", "right", "b2", "b2_spot", "overlap_area", hands=("right",)),
    ],
    [
        act("release", "left", "b1", "drop", "overlap_area", hands=("left",)),
        act(
            "move_to",
            "right",
            "b2",
            "b2_spot",
            "overlap_area",
            "tray",
            "overlap_area",
            hands=("right",),
        ),
    ],
    [act("release", "right", "b2", "tray", "overlap_area", hands=("right",))],
]


def test_arms_that_would_cross_are_rejected_under_safe_only(domain, plan):
    problem = parse_problem((FIXTURES / "arms_cross.pddl").read_text())
    crossing = with_steps(plan, CROSSING_STEPS)
    safe = ParallelRule(mode="safe", y=CROSSING_Y, things=frozenset({"b1", "b2"}))
    report = execute_problem(domain, problem, crossing, safe)
    assert not report.success
    failure = report.failure
    assert failure.rule == "arms-cross" and failure.step == 1
    assert failure.hand == "left" and failure.action.startswith("(move_to left b1")
    assert "(grasp right b2 b2_spot overlap_area)" in failure.reason
    assert "y -0.070..+0.300" in failure.reason and "y +0.090" in failure.reason
    assert "0.12 m" in failure.reason
    free = safe.model_copy(update={"mode": "free"})
    assert execute_problem(domain, problem, crossing, free).success
    assert execute_problem(domain, problem, crossing).success  # no scene: free
