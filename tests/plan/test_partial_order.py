from llmmap.pddl.grounding import ground
from llmmap.plan.model import PlanStats
from llmmap.plan.partial_order import (
    first_fault,
    plan_from_sequence,
    sequential_plan,
    transitive_reduction,
)

from ..execute.test_executor import run

STATS = PlanStats(planner="test", planner_s=0.0)


def sequence(task, *labels):
    by_label = {str(a): a for a in task.actions}
    return [by_label[label] for label in labels]


HANDOVER = (
    "(grasp right b2 b2_spot right_area)",
    "(move_to right b2 b2_spot right_area hand1 overlap_area)",
    "(release right b2 hand1 overlap_area)",
    "(grasp left b1 b1_spot left_area)",
    "(move_to left b1 b1_spot left_area tray left_area)",
    "(release left b1 tray left_area)",
    "(grasp left b2 hand1 overlap_area)",
    "(move_above left b2 b1 hand1 overlap_area left_area)",
    "(place left b2 b1 left_area)",
)


def test_deordering_runs_the_hands_in_parallel(domain, handover_problem):
    actions = sequence(ground(domain, handover_problem), *HANDOVER)
    plan = plan_from_sequence(actions, STATS)
    assert plan.makespan == 6
    assert [len(s) for s in plan.steps] == [2, 2, 2, 1, 1, 1]
    assert run(domain, handover_problem, plan).success


def test_sequential_plan_keeps_one_action_per_step(domain, handover_problem):
    actions = sequence(ground(domain, handover_problem), *HANDOVER)
    plan = sequential_plan(actions, STATS)
    assert plan.makespan == 9 and all(len(s) == 1 for s in plan.steps)
    assert run(domain, handover_problem, plan).success


def test_transitive_reduction_drops_implied_edges():
    assert transitive_reduction(3, {(0, 1), (1, 2), (0, 2)}) == {(0, 1), (1, 2)}


def test_first_fault_finds_what_breaks_a_plan_and_nothing_in_a_good_one(domain, handover_problem):
    task = ground(domain, handover_problem)
    actions = sequence(task, *HANDOVER)
    init, goal = handover_problem.init, handover_problem.goal
    assert first_fault(init, goal, [[a] for a in actions]) is None
    # The left hand takes b2 from the overlap before the right hand has put it there.
    early = [actions[6], *actions[:6], *actions[7:]]
    assert "needs (object_at_area b2 overlap_area) (object_at_point b2 hand1)" in first_fault(
        init, goal, [[a] for a in early]
    )
    # Both hands grasp b2 at the overlap in one step: each deletes that b2 is free.
    (snatch,) = sequence(task, "(grasp right b2 hand1 overlap_area)")
    both = [[actions[0], actions[3]], [actions[1], actions[4]], [actions[2], actions[5]]]
    both.append([actions[6], snatch])
    assert "step 3: (grasp right b2 hand1 overlap_area) interferes with (grasp left b2" in (
        first_fault(init, goal, both)
    )
    assert "the goal does not hold" in first_fault(init, goal, [[a] for a in actions[:-1]])
