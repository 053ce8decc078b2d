"""The LLM prompts speak the scene's robot: its hands (and how a person calls them), the
areas each reaches and where two hands meet; NICOL's prompt reads as it always has."""

from pathlib import Path

import pytest

from llmmap.formats import read_scene
from llmmap.llm.mock import MockModel
from llmmap.plan.llm_direct import LlmDirectPlanner
from llmmap.problem import prompts
from llmmap.problem.llm_writer import LlmProblemWriter, WriterMode
from llmmap.tasks.registry import generate

SCENES = Path(__file__).parent / "fixtures" / "scenes"
DUAL = read_scene(SCENES / "dual_nicol.json")
THREE = read_scene(SCENES / "three_arm.json")
NICOL = generate("servefruit", 2).scene


def user_prompt(scene, mode=WriterMode.GOAL) -> str:
    writer = LlmProblemWriter(MockModel(["(and)"]), mode)
    system, user = writer.prompt(scene, "lift the bowl with both hands", "p")
    return system.content + "\n" + user.content


def test_nicol_prompts_keep_their_words():
    text = user_prompt(NICOL)
    assert "asks a two-armed robot to do" in text
    assert "The robot has two hands, left and right" in text
    assert "The left hand reaches left_area and overlap_area; the right hand reaches " in text
    assert "Hands meet only in overlap_area, where one hands a thing to another." in text
    assert "robot cells" not in text and "three-arm" not in text  # examples on NICOL only
    assert "lifted by both" in text


@pytest.mark.parametrize("mode", list(WriterMode))
def test_a_dual_nicol_prompt_names_its_four_hands_their_labels_and_where_they_meet(mode):
    text = user_prompt(DUAL, mode)
    assert "asks a robot with four arms to do" in text
    assert "two-armed" not in text
    assert (
        "The robot has four hands, left1 (the left robot's left hand), right1 (the left robot's "
        "right hand), left2 (the right robot's left hand) and right2 (the right robot's right "
        "hand)"
    ) in text
    assert "the right1 hand reaches left_overlap_area and middle_area" in text
    assert (
        "Hands meet only in left_overlap_area (left1 and right1), middle_area (right1 and left2) "
        "and right_overlap_area (left2 and right2)"
    ) in text
    assert "lifted, and handed to the person, by such a pair" in text
    assert "lifted by two hands at once" in text  # the bowl, in the scene's description
    assert "The examples below are on the robot cells nicol and three-arm" in text


def test_a_three_arm_prompt_says_the_middle_arm_reaches_three_areas():
    text = user_prompt(THREE)
    assert "left (the left arm), middle (the middle arm) and right (the right arm)" in text
    assert (
        "the middle hand reaches left_overlap_area, middle_area and right_overlap_area" in text
    )
    assert "left_overlap_area (left and middle) and right_overlap_area (middle and right)" in text


def test_the_direct_planner_prompt_speaks_the_same_robot():
    system, user = LlmDirectPlanner(MockModel(["{}"])).prompt(DUAL, "lift the bowl")
    assert "a robot with four arms" in system.content
    assert "left2 (the right robot's left hand)" in user.content
    assert "The examples below are on the robot cells nicol and three-arm" in user.content
    nicol_system, nicol_user = LlmDirectPlanner(MockModel(["{}"])).prompt(NICOL, "lift it")
    assert "a two-armed robot" in nicol_system.content
    assert "three-arm" not in nicol_user.content


def test_every_prompt_template_is_filled():
    for scene in (NICOL, DUAL, THREE):
        assert "$" not in prompts.system_text(scene)
        assert "$" not in prompts.knowledge(scene)
