"""StackBlock motions fixed against the plans the deterministic planner returns (issue #9):
each test replays such a plan as the planner returned it and checks the tower is built with
no contact of an arm with the other arm or with an object its action does not name."""

from __future__ import annotations

import importlib.util

import pytest

from llmmap.tasks.registry import generate
from tests.simulate.test_motions import _plan

if not all(importlib.util.find_spec(m) for m in ("mujoco", "mink", "gymnasium_robotics")):
    pytest.skip("the simulator extra is not installed", allow_module_level=True)


def _without_contact(family: str, seed: int, *steps: str) -> None:
    """Simulate the plan on the instance: it reaches the goal, nothing is dropped or
    toppled, no reach fails and no arm touches the other or an object it does not work on."""
    from llmmap.simulate import simulator

    task = generate(family, seed)
    runner = simulator().Runner(task)
    report = simulator()._run(runner, task, _plan(*steps), lambda _s: None, None, None)
    assert report.success, report.failures
    assert report.arm_arm_contacts == 0, report.failures
    assert report.arm_object_contacts == 0, [s for s in report.steps if s.arm_object_contacts]


@pytest.mark.slow
def test_a_right_hand_puts_a_block_beside_one_in_the_middle_on_its_own_side():
    # The purple block still stands at its spot (0.655, 0.186) when the right hand brings the
    # white block there: put beside it on the left it was out of the right arm's reach.
    _without_contact(
        "stackblock-5",
        6,
        "grasp left brown_block brown_block_spot left_area | "
        "grasp right white_block white_block_spot right_area",
        "move_to left brown_block brown_block_spot left_area tray left_area | "
        "move_to right white_block white_block_spot right_area purple_block_spot overlap_area",
        "release left brown_block tray left_area | "
        "release right white_block purple_block_spot overlap_area",
        "grasp left white_block purple_block_spot overlap_area",
        "move_to left white_block purple_block_spot overlap_area tray left_area",
        "release left white_block tray left_area",
        "grasp left orange_block orange_block_spot left_area",
        "move_above left orange_block white_block orange_block_spot left_area left_area",
        "place left orange_block white_block left_area",
        "grasp left purple_block purple_block_spot overlap_area",
        "move_above left purple_block orange_block purple_block_spot overlap_area left_area",
        "place left purple_block orange_block left_area",
        "grasp left yellow_block yellow_block_spot left_area",
        "move_above left yellow_block brown_block yellow_block_spot left_area left_area",
        "place left yellow_block brown_block left_area",
    )


@pytest.mark.slow
def test_a_block_beside_another_is_taken_across_the_faces_that_keep_the_fingers_off_it():
    # The right hand puts the black block 7.5 cm beside the yellow one; the left hand took it
    # across the line to the yellow block, an opened finger on the yellow block for 18 ticks.
    _without_contact(
        "stackblock-5",
        8,
        "grasp right black_block black_block_spot right_area",
        "move_to right black_block black_block_spot right_area yellow_block_spot overlap_area",
        "release right black_block yellow_block_spot overlap_area",
        "grasp left black_block yellow_block_spot overlap_area | "
        "grasp right blue_block blue_block_spot right_area",
        "move_to left black_block yellow_block_spot overlap_area tray left_area | "
        "move_to right blue_block blue_block_spot right_area handover_2 overlap_area",
        "release left black_block tray left_area | "
        "release right blue_block handover_2 overlap_area",
        "grasp left blue_block handover_2 overlap_area",
        "move_above left blue_block black_block handover_2 overlap_area left_area",
        "place left blue_block black_block left_area",
        "grasp left orange_block orange_block_spot left_area",
        "move_above left orange_block blue_block orange_block_spot left_area left_area",
        "place left orange_block blue_block left_area",
        "grasp left yellow_block yellow_block_spot overlap_area",
        "move_above left yellow_block orange_block yellow_block_spot overlap_area left_area",
        "place left yellow_block orange_block left_area",
        "grasp left white_block white_block_spot left_area",
        "move_above left white_block yellow_block white_block_spot left_area left_area",
        "place left white_block yellow_block left_area",
    )
