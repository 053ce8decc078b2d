"""The lower bound on the makespan (llmmap.plan.landmarks): sound, and tight where one hand or
one pair of hands alone reaches the pile."""

import sys
from pathlib import Path

import pytest

from llmmap.domain import bimanual_domain
from llmmap.pddl.grounding import ground
from llmmap.pddl.parser import parse_goal
from llmmap.pipeline import problem_name
from llmmap.plan.landmarks import busiest_hand
from llmmap.plan.optimal import OptimalPlanner, prepare
from llmmap.plan.parallel import ParallelRule
from llmmap.problem.writer import scene_problem
from llmmap.tasks.registry import generate

sys.path.insert(0, str(Path(__file__).parent))
from test_three_hands import BOWL, brute_force_makespan  # noqa: E402


@pytest.fixture(scope="module")
def domain():
    return bimanual_domain()


def answer_key(family: str, seed: int, cell: str = "nicol"):
    task = generate(family, seed, cell)
    return task, scene_problem(
        task.scene, parse_goal(task.goal_pddl), problem_name(task), "answer key"
    )


CASES = [
    ("stackblock-4", 0, "nicol"),
    ("stackblock-5", 2, "nicol"),
    ("servewater", 1, "nicol"),
    ("servefruit", 1, "nicol"),
    ("rearrange", 2, "nicol"),
    ("serve-both", 0, "nicol"),
    ("stack-and-serve", 0, "nicol"),
    ("handover-chain", 0, "three-arm"),
    ("handover-chain", 0, "dual-nicol"),
    ("servefruit-far", 1, "dual-nicol"),
]


@pytest.mark.parametrize(("family", "seed", "cell"), CASES)
def test_the_bounds_never_exceed_what_the_planner_proves(domain, family, seed, cell):
    task, problem = answer_key(family, seed, cell)
    prepared = prepare(domain, problem)
    for mode in ("free", "safe"):
        plan = OptimalPlanner().solve(
            domain, problem, 60, ParallelRule.from_scene(task.scene, mode)
        )
        assert plan.stats.makespan_optimal
        assert prepared.lower_bound <= plan.makespan
        assert prepared.fewest_actions <= len(plan.actions)


def test_the_left_hand_alone_reaching_the_tray_must_place_every_block(domain):
    # dual-nicol: the tray lies in the left area, which only the left robot's left hand
    # reaches, so it grasps, brings and sets down each of the 8 blocks itself.
    _, problem = answer_key("stackblock-8x2", 2, "dual-nicol")
    prepared = prepare(domain, problem)
    assert 22 <= prepared.lower_bound <= 27  # 27: the minimum the planner proves


def test_a_pile_within_the_reach_of_two_hands_is_shared_between_them(domain):
    # dual-nicol seed 0: the tray lies in the middle area, reached by right1 and left2.
    _, problem = answer_key("stackblock-8x2", 0, "dual-nicol")
    assert 11 <= prepare(domain, problem).lower_bound <= 17


def test_landmarks_for_a_team_of_two_hands_share_its_steps(domain):
    task = ground(domain, BOWL)
    index = {str(a): i for i, a in enumerate(task.actions)}

    def either(middle: str, right: str) -> frozenset[int]:
        return frozenset({index[middle], index[right]})

    # Three landmarks, each done by the middle hand or the right one: no hand must do any,
    # but the two of them do three actions, so they need two steps.
    found = [
        either(
            "(grasp middle apple ho_right right_overlap_area)",
            "(grasp right apple apple_spot right_area)",
        ),
        either(
            "(move_to middle apple apple_spot right_area bowl_spot left_overlap_area)",
            "(move_above right apple bowl apple_spot right_area right_area)",
        ),
        either(
            "(grasp middle apple bowl_spot left_overlap_area)",
            "(grasp right apple ho_right right_overlap_area)",
        ),
    ]
    assert busiest_hand(task, found) == 2
    assert busiest_hand(task, found[:2]) == 1


@pytest.mark.slow
def test_the_bound_reaches_the_brute_force_minimum_of_a_pile_of_four(domain):
    task, problem = answer_key("stackblock-4", 1)
    assert prepare(domain, problem).lower_bound == 12
    assert brute_force_makespan(problem, domain, ParallelRule(), cap=12) == 12
