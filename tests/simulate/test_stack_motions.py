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
def test_a_block_put_beside_another_in_the_middle_is_put_and_taken_without_touching_it():
    # The yellow block still stands at its spot (0.566, 0.161) when the right hand brings the
    # black block there: put beside it on the left, 7 cm from the white block too, the right
    # hand touched them; put on the right, the left hand took it across the line to the
    # yellow block, an opened finger on that (18 ticks).  (Seed 6's plan, where the
    # white block went left of the purple one, is replayed in test_motions.py.)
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
