import dataclasses
from pathlib import Path

import pytest

from llmmap.domain import bimanual_domain
from llmmap.pddl.grounding import instantiate
from llmmap.pddl.parser import parse_problem
from llmmap.plan.multiagent import build_ma_problem, hand_split, to_ground_action
from tests.conftest import FIXTURES as SHARED_FIXTURES

pytest.importorskip("unified_planning")

FIXTURES = Path(__file__).parent / "fixtures"
SINGLE_HAND = {"grasp", "move_to", "release", "push", "pour", "move_above", "place", "place_in"}
JOINT = {"co_hold_with_right", "co_move_to_with_right"}  # the first hand does them


@pytest.fixture(scope="module")
def problem():
    return parse_problem((FIXTURES / "up_toy.pddl").read_text())


@pytest.fixture(scope="module")
def view(problem):
    return build_ma_problem(bimanual_domain(), problem)


def test_agents_are_the_hands_in_lower_case(view):
    assert [a.name for a in view.agents] == ["left", "right"]


def test_hand_predicates_split_by_what_the_joint_skills_touch(problem):
    split = hand_split(bimanual_domain(), problem)
    assert split.shared == {"available", "lifting"}  # co_hold writes the other hand's
    assert split.public == {"control", "arm_access"}  # joint skills only read the other's
    assert split.private == {"arm_at"}


def test_agent_and_environment_fluents(view):
    for agent in view.agents:
        assert {f.name for f in agent.private_fluents} == {"arm_at"}
        assert {f.name for f in agent.public_fluents} == {"control", "arm_access"}
        # The hand argument is dropped: arm_access is about the agent's own hand.
        assert [p.name for p in agent.fluent("arm_access").signature] == ["a"]
    shared = {f.name: f for f in view.ma_environment.fluents}
    assert {"available", "lifting", "on", "object_at_point", "above"} <= set(shared)
    assert not {"control", "arm_access", "arm_at"} & set(shared)
    assert [p.type.name for p in shared["lifting"].signature] == ["thing", "hand"]
    # No user type may be called "object": FMAP's parser overflows its stack on it.
    assert "object" not in {t.name for t in view.user_types}


def test_each_agent_has_its_actions(view):
    left, right = view.agents
    assert {a.name for a in left.actions} == SINGLE_HAND | JOINT
    assert {a.name for a in right.actions} == SINGLE_HAND
    grasp = right.action("grasp")
    assert [p.name for p in grasp.parameters] == ["o", "p", "a"]  # the hand is the agent


def test_joint_skill_reads_the_other_hand(view):
    co_hold = view.agent("left").action("co_hold_with_right")
    conditions = {str(c) for c in co_hold.preconditions}
    assert "right.control" in conditions
    assert "available(right_hand)" in conditions
    assert any("right.arm_access" in c for c in conditions)
    effects = {str(e.fluent) for e in co_hold.effects}
    assert {"lifting(o, right_hand)", "available(right_hand)"} <= effects


def test_initial_state_and_goal(view):
    values = {str(k) for k, v in view.explicit_initial_values.items() if v.is_true()}
    assert {"left.control", "right.arm_access(right_area)", "available(left_hand)"} <= values
    goals = {str(g) for g in view.goals}
    assert goals == {"object_at_point(b1, tray)", "on(b2, b1)", "is_free(b2)"}


def test_actions_map_back_with_the_agent_as_hand(problem):
    domain = bimanual_domain()
    objects = problem.all_objects(domain)
    got = to_ground_action(domain, problem, "grasp", "right", ["b2", "b2_spot", "right_area"])
    args = ("right", "b2", "b2_spot", "right_area")
    want = instantiate(domain, objects, domain.actions["grasp"], args)
    assert got == want
    joint = to_ground_action(
        domain, problem, "co_hold_with_right", "left", ["b2", "hand1", "overlap_area"]
    )
    assert joint.hands == ("left", "right")
    assert joint.args == ("left", "right", "b2", "hand1", "overlap_area")


def test_three_hands_are_three_agents_with_a_joint_action_per_partner():
    domain = bimanual_domain()
    problem = parse_problem((SHARED_FIXTURES / "three_hands_bowl.pddl").read_text())
    view = build_ma_problem(domain, problem)
    assert [a.name for a in view.agents] == ["left", "middle", "right"]
    joint = {a.name: {b.name for b in a.actions} - SINGLE_HAND for a in view.agents}
    # (partners left middle) (partners left right) (partners middle right): the first does it.
    assert joint == {
        "left": {"co_hold_with_middle", "co_move_to_with_middle"}
        | {"co_hold_with_right", "co_move_to_with_right"},
        "middle": {"co_hold_with_right", "co_move_to_with_right"},
        "right": set(),
    }
    assert "partners" not in {f.name for f in view.ma_environment.fluents}
    hold = to_ground_action(
        domain, problem, "co_hold_with_right", "middle", ["bowl", "ho_right", "right_overlap_area"]
    )
    assert hold.args[:2] == ("middle", "right") and hold.hands == ("middle", "right")


def test_a_pair_that_is_not_partners_has_no_joint_action(problem):
    lone = dataclasses.replace(
        problem, init=frozenset(a for a in problem.init if a.predicate != "partners")
    )
    left = build_ma_problem(bimanual_domain(), lone).agent("left")
    assert {a.name for a in left.actions} == SINGLE_HAND
