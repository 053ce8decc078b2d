"""Generated tasks on cells of three and four arms, each replayed on the plan the optimal
planner returned under `--parallel safe` (saved in fixtures/): plans that failed in the
simulator before its multi-arm fixes, now reaching the goal with no arm touching another."""

from __future__ import annotations

import importlib.util
from pathlib import Path

import pytest

from llmmap.execute.ground_truth import validate
from llmmap.formats import read_plan
from llmmap.tasks.registry import generate

if not all(importlib.util.find_spec(m) for m in ("mujoco", "mink", "gymnasium_robotics")):
    pytest.skip("the simulator extra is not installed", allow_module_level=True)

FIXTURES = Path(__file__).parent / "fixtures"

# (family, cell, seed): what failed before.
FIXED = [
    # The last hand brought the cup to the mat beside its own base pointing down, which the
    # Panda does not reach there: 3.4 cm short.  It now takes the cup leaning.
    ("handover-chain", "dual-nicol", 0),
    # Four hands: an idle hand rested where its neighbour brought a block to another block's
    # spot, 213 ticks of contact; the leaning palm swept piles beside the one it built.
    ("stackblock-8x2", "dual-nicol", 9),
    # The middle arm rested leaning towards the left arm's area, 7 cm from where the left
    # hand took a block: 393 ticks of contact.
    ("stackblock-6", "three-arm", 3),
    # The middle arm turned the block it carried past its base half round, the way that
    # drove its wrist into its limit: 11.4 cm and 76 degrees off.
    ("handover-chain", "three-arm", 1),
    # A leaning cup brought to a mat beside the base, the forearm on the shoulder there:
    # set down 3.4 cm off the mat.
    ("handover-chain", "three-arm", 4),
    # A block 11.6 cm from the base taken leaning 20 degrees, the forearm through the
    # shoulder: the fingers closed 4.3 cm beside it.
    ("stackblock-6", "three-arm", 6),
]


@pytest.mark.slow
@pytest.mark.parametrize(("family", "cell", "seed"), FIXED)
def test_a_generated_multi_arm_plan_reaches_its_goal_without_contact(family, cell, seed):
    from llmmap.simulate import simulator

    task = generate(family, seed, cell)
    plan = read_plan(FIXTURES / f"{family}-{cell}-{seed}.plan.json")
    assert len(plan.hands) == len(task.scene.robot_cell.hands) > 2
    assert validate(task, plan).success  # the plan is the task's
    report = simulator().simulate(task, plan)
    assert report.goal_reached, report.failures
    assert report.arm_arm_contacts == 0, report.failures
    assert report.reach_failures == 0 and not report.dropped, report.failures
    assert report.success
