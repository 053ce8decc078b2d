"""Robot cells other than NICOL in the simulator: one arm per hand at its mount, any table."""

from __future__ import annotations

import importlib.util

import numpy as np
import pytest

from llmmap.execute.ground_truth import validate
from llmmap.pipeline import plan_scene
from tests.simulate.tiny import dual_nicol_chain_task, three_arm_plan, three_arm_task

# Not imported here: MuJoCo picks its GL backend on import, and llmmap.simulate chooses it.
if not all(importlib.util.find_spec(m) for m in ("mujoco", "mink", "gymnasium_robotics")):
    pytest.skip("the simulator extra is not installed", allow_module_level=True)


@pytest.mark.slow
def test_three_arms_hand_a_block_on_and_stack_on_it_judged_from_poses():
    from llmmap.simulate import simulator

    task, plan = three_arm_task(), three_arm_plan()
    assert validate(task, plan).success  # the symbolic executor agrees it is a plan
    runner = simulator().Runner(task)
    assert runner.world.hands == ("left", "middle", "right")
    for hand in runner.world.hands:  # each arm stands at its hand's mount
        mount = next(h.mount for h in task.scene.robot_cell.hands if h.name == hand)
        base = runner.world.pose(f"{hand}/panda0_link0")[0]
        assert np.allclose(base[:2], [mount.x, mount.y], atol=1e-6)
    report = simulator()._run(runner, task, plan, lambda _s: None, None, None)
    assert report.success and report.goal_reached, report.failures
    assert report.arm_arm_contacts == 0 and report.reach_failures == 0
    red, blue = runner.world.pose("red_block")[0], runner.world.pose("blue_block")[0]
    tray = task.scene.point("tray").position
    assert np.hypot(red[0] - tray.x, red[1] - tray.y) < 0.05  # handed over, then on the tray
    assert np.hypot(blue[0] - red[0], blue[1] - red[1]) < 0.02 and blue[2] > red[2] + 0.04
    assert all(s.hands_gap_y > 0 for s in report.steps)  # no two neighbours crossed


@pytest.mark.slow
def test_the_camera_frames_the_whole_wider_table():
    from llmmap.simulate import simulator

    simulator(render=True)
    from llmmap.simulate.render import Recorder

    task = three_arm_task()
    runner = simulator().Runner(task)
    recorder = Recorder(runner.world.model, runner.world.data, (160, 120), 5, task.scene.table)
    try:
        table = recorder.visible("table_top")
        assert table.mean() > 0.08  # the arms stand in front of part of it
        # Both ends of the 2 m table are inside the picture: it touches neither side.
        assert not table[:, 0].any() and not table[:, -1].any()
        columns = np.flatnonzero(table.any(axis=0))
        assert columns[0] < 40 and columns[-1] > 120  # and it spans most of the width
    finally:
        recorder.close()


@pytest.mark.slow
@pytest.mark.parametrize(
    ("make_task", "hands"),
    [(three_arm_task, 3), (dual_nicol_chain_task, 4)],
)
def test_the_optimal_planners_plan_for_a_cell_runs_on_its_arms(make_task, hands):
    from llmmap.simulate import simulator

    task = make_task()
    run = plan_scene(task.scene, goal=task.goal_pddl, planner="optimal")
    assert len(run.plan.hands) == hands
    grasps = [a for a in run.plan.actions if a.action == "grasp"]
    assert len({a.hands[0] for a in grasps}) == hands  # every arm takes a block on its way
    report = simulator().simulate(task, run.plan)
    assert report.success, report.failures
    assert report.arm_arm_contacts == 0 and report.reach_failures == 0
