"""Instructions checked before any writer sees them; --goal checked against the scene; any goal
said back in the scene's words."""

from pathlib import Path

import pytest

from llmmap.errors import InputError
from llmmap.formats import read_scene
from llmmap.pddl.model import Atom
from llmmap.pddl.parser import parse_goal
from llmmap.problem.goal import check_instruction, goal_in_words, read_goal
from llmmap.tasks.registry import generate

SERVEWATER = generate("servewater", 3).scene
SERVEFRUIT = generate("servefruit", 1).scene


@pytest.mark.parametrize(
    ("instruction", "message"),
    [
        ("", "the instruction is empty"),
        (" \n\t ", "the instruction is empty"),
        ("stack the blocks " * 200, "the instruction has 3399 characters; at most 2000"),
        ("pour\x00 it", r"control character \(U\+0000\) at character 5"),
        ("pour \x1b[31mit", r"control character \(U\+001B\)"),
        ("pour \x85it", r"control character \(U\+0085\)"),
    ],
)
def test_bad_instructions_are_refused_saying_why(instruction, message):
    with pytest.raises(InputError, match=message):
        check_instruction(instruction)


def test_an_instruction_may_span_lines_and_use_any_script():
    text = "Gieß das Wasser um.\n\tThen serve the cup — 请.\n"
    assert check_instruction(text) == text.strip()
    assert len(check_instruction("a" * 2000)) == 2000


def test_a_goal_is_checked_against_the_domain_and_the_scene():
    goal = read_goal(SERVEWATER, "(and (has_water yellow_cup) (lifting yellow_cup left))")
    assert goal == (Atom("has_water", ("yellow_cup",)), Atom("lifting", ("yellow_cup", "left")))


@pytest.mark.parametrize(
    ("goal", "message"),
    [
        ("pour the water", "not a PDDL goal"),
        ("(and (has_water yellow_cup)", "not a PDDL goal"),
        ("(and)", "--goal is empty"),
        ("(holds yellow_cup)", "unknown predicate 'holds'; the domain's predicates: above"),
        ("(on yellow_cup)", "on takes 2 arguments"),
        (
            "(has_water green_cup)",
            "'green_cup' is not in the scene; has_water needs an object there, and the scene "
            "has: blue_cup, yellow_cup",
        ),
        ("(object_at_point yellow_cup left_area)", "'left_area' has type area"),
        ("(lifting yellow_cup middle)", "needs a hand there, and the scene has: left, right"),
    ],
)
def test_a_bad_goal_says_what_the_scene_has_instead(goal, message):
    with pytest.raises(InputError) as error:
        read_goal(SERVEWATER, goal)
    assert message in str(error.value)


def test_the_goal_in_words_is_one_line_per_condition_in_the_scenes_labels():
    goal = parse_goal(
        "(and (has_water yellow_cup) (object_at_point blue_cup store_point) (is_free blue_cup)"
        " (object_at_point yellow_cup serve_point) (object_at_area blue_cup left_area))"
    )
    assert goal_in_words(SERVEWATER, goal) == (
        "the yellow cup holds water",
        "the blue cup is at the store point on the brown box",
        "the blue cup is free: nothing on it, no hand holding it",
        "the yellow cup is held out at the serve point in front of the human",
        "the blue cup is in the left area",
    )


def test_both_hands_lifting_one_thing_is_one_line_and_fruit_is_in_the_bowl():
    goal = parse_goal(
        "(and (on apple bowl) (lifting bowl left) (lifting bowl right) (lifting apple left)"
        " (on red_block apple) (object_at_point apple apple_spot))"
    )
    assert goal_in_words(SERVEFRUIT, goal)[:4] == (
        "the apple is in the bowl",
        "the bowl is held up by both hands",
        "the apple is held up by the left hand",
        "red_block rests on the apple",  # not in the scene: said by its name
    )
    assert goal_in_words(SERVEFRUIT, goal)[4] == "the apple is back where it started"


def test_the_goal_in_words_calls_hands_of_other_cells_by_their_labels():
    scene = read_scene(Path(__file__).parent / "fixtures" / "scenes" / "dual_nicol.json")
    goal = parse_goal("(and (lifting bowl right1) (lifting bowl left2) (lifting apple left1))")
    assert goal_in_words(scene, goal) == (
        "the bowl is held up by both the left robot's right hand and the right robot's left hand",
        "the apple is held up by the left robot's left hand",
    )
