"""Words about another cell's hands, planned end to end: read, planned, executed (slow: a
scene of four hands takes the default planner several seconds)."""

from pathlib import Path

import pytest

from llmmap.formats import read_scene
from llmmap.pipeline import plan_scene

SCENES = Path(__file__).parent.parent / "problem" / "fixtures" / "scenes"


@pytest.mark.slow
def test_a_dual_nicol_instruction_naming_a_robots_hand_is_planned_and_executed():
    scene = read_scene(SCENES / "dual_nicol.json")
    run = plan_scene(scene, "hold the green block with the right robot's left hand")
    assert run.goal_pddl == "(lifting green_block left2)"
    assert run.report.success
    assert [a.args[0] for step in run.plan.steps for a in step] == ["left2"]


@pytest.mark.slow
def test_a_bulky_thing_served_on_three_arms_is_held_by_the_pair_that_reaches_the_person():
    scene = read_scene(SCENES / "three_arm.json")
    run = plan_scene(scene, "give the bowl to the person")
    assert "(lifting bowl middle)" in run.goal_pddl and "(lifting bowl right)" in run.goal_pddl
    assert run.report.success
