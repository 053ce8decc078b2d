"""Generated tasks on cells with more hands are planned and the plans pass the executor."""

import pytest

from llmmap.pipeline import plan_scene
from llmmap.tasks.registry import generate


def plan_answer_key(family: str, seed: int, cell: str):
    """Plan the task's true goal (the answer key) in its scene, and execute the plan."""
    task = generate(family, seed, cell)
    return task, plan_scene(task.scene, goal=task.goal_pddl, timeout=120)


@pytest.mark.parametrize(("cell", "hands"), [("nicol", 2), ("three-arm", 3), ("dual-nicol", 4)])
def test_handover_chain_takes_three_steps_per_hand_on_the_way(cell, hands):
    """Found by hand: every hand in the chain grasps, moves and lets go, one after another
    (the next hand can grasp only what is let go), and the chain is every hand of the cell."""
    for seed in (0, 1):
        task, run = plan_answer_key("handover-chain", seed, cell)
        assert run.report.success, run.report.failure
        assert run.plan.makespan == 3 * hands
        assert run.plan.stats.makespan_optimal
        assert len(run.plan.actions) == 3 * hands
        assert {a.hands[0] for a in run.plan.actions} == set(task.scene.robot_cell.hand_names)


@pytest.mark.parametrize("cell", ["three-arm", "dual-nicol"])
def test_a_small_stacking_task_is_planned_and_executed(cell):
    task, run = plan_answer_key("stackblock-4x2", 0, cell)
    assert run.report.success, run.report.failure
    assert run.plan.stats.makespan_optimal
    assert list(run.plan.hands) == list(task.scene.robot_cell.hand_names)


@pytest.mark.slow
@pytest.mark.parametrize("cell", ["three-arm", "dual-nicol"])
@pytest.mark.parametrize("family", ["stackblock-6", "servefruit-far"])
def test_larger_cell_tasks_are_planned_and_executed(cell, family):
    for seed in (0, 1, 2):
        _, run = plan_answer_key(family, seed, cell)
        assert run.report.success, (seed, run.report.failure)
        assert run.plan.stats.makespan_optimal
