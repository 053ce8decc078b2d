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
