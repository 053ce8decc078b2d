"""Skills that took physics to get right: pouring the beads, grasping beside an arm's base."""

from __future__ import annotations

import importlib.util

import pytest

from llmmap.pipeline import plan_task
from llmmap.tasks.registry import generate

if not all(importlib.util.find_spec(m) for m in ("mujoco", "mink", "gymnasium_robotics")):
    pytest.skip("the simulator extra is not installed", allow_module_level=True)


def _simulated(family: str, seed: int):
    from llmmap.simulate import judge, simulator

    task = generate(family, seed)
    plan = plan_task(task, planner="optimal").plan
    runner = simulator().Runner(task)
    report = simulator()._run(runner, task, plan, lambda _s: None, None, None)
    return task, runner, report, judge


@pytest.mark.slow
def test_the_poured_water_ends_in_the_target_cup():
    task, runner, report, judge = _simulated("servewater", 0)
    target = task.target.target_cup
    inside = sum(judge._in_cup(runner.world, target, b) for b in runner.world.beads)
    assert inside >= len(runner.world.beads) * judge.BEADS_IN_SHARE, report.failures
    assert report.success, report.failures


@pytest.mark.slow
def test_a_block_beside_the_arms_base_is_grasped_within_the_reach_tolerance():
    # StackBlock-4 seed 3 has the left hand take a block 17 cm in front of its base.
    _task, _runner, report, _judge = _simulated("stackblock-4", 3)
    assert report.reach_failures == 0, report.failures


@pytest.mark.slow
def test_the_ik_sees_where_the_forearm_would_go_through_the_shoulder():
    import numpy as np

    from llmmap.simulate import simulator
    from llmmap.simulate.ik import Pose
    from llmmap.simulate.skills import FINGER_REACH, GRIP_ABOVE_BOTTOM, _tilted_grasp, top_down

    # ServeFruit 13: the apple 23 cm in front of the left arm's base, at grasp height.
    runner = simulator().Runner(generate("servefruit", 13))
    at = runner.hands.object_pose("apple").position + [0.0, 0.0, GRIP_ABOVE_BOTTOM + FINGER_REACH]
    down = runner.ik.reach_solution("left", Pose(at, top_down(0.0)), 0.01, 0.17)
    assert down is not None  # within the reach tolerance, the IK says ...
    assert runner.ik.self_clearance("left", down) < 0  # ... but through the shoulder
    leaned = Pose(*_tilted_grasp(runner.hands, "left", "apple", at))
    assert runner.hands.self_clearance("left", leaned) > 0.01
    assert np.dot(leaned.rotation[:2, 2], [0.3 - at[0], 0.45 - at[1]]) > 0  # towards the base
