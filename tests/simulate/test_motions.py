"""Motions fixed against plans that failed in the simulator: each test runs such a plan (as the
optimal planner once returned it) and checks what went wrong no longer does."""

from __future__ import annotations

import importlib.util

import pytest

from llmmap.plan.model import ParallelPlan, PlanAction
from llmmap.tasks.registry import generate
from tests.simulate.tiny import one_block_task

if not all(importlib.util.find_spec(m) for m in ("mujoco", "mink", "gymnasium_robotics")):
    pytest.skip("the simulator extra is not installed", allow_module_level=True)

JOINT = ("co_hold", "co_move_to")


def _plan(*steps: str) -> ParallelPlan:
    """A plan from lines of actions, a step's actions separated by ' | '."""
    built = []
    for line in steps:
        actions = []
        for text in line.split(" | "):
            action, *args = text.split()
            hands = tuple(args[:2]) if action in JOINT else (args[0],)
            actions.append(PlanAction(action=action, args=tuple(args), hands=hands))
        built.append(tuple(actions))
    return ParallelPlan(makespan=len(built), steps=tuple(built))


def _succeeds(family: str, seed: int, plan: ParallelPlan):
    """Simulate the plan on the instance; it succeeds, with nothing dropped or toppled and no
    arm-arm contact."""
    from llmmap.simulate import judge, simulator

    task = generate(family, seed)
    runner = simulator().Runner(task)
    report = simulator()._run(runner, task, plan, lambda _s: None, None, None)
    assert not report.dropped, report.failures
    assert report.arm_arm_contacts == 0, report.failures
    assert report.success, report.failures
    return task, runner, judge


@pytest.mark.slow
def test_a_block_placed_after_its_hand_parked_it_leaves_the_pile_beside_standing():
    # Two piles side by side on the tray; the right hand parks the purple block while the left
    # places, then places it: straight down from where it parked, it swept the other pile over.
    plan = _plan(
        "grasp left red_block red_block_spot left_area | "
        "grasp right pink_block pink_block_spot overlap_area",
        "move_to left red_block red_block_spot left_area tray overlap_area",
        "release left red_block tray overlap_area",
        "grasp left yellow_block yellow_block_spot left_area | "
        "move_to right pink_block pink_block_spot overlap_area tray overlap_area",
        "release right pink_block tray overlap_area",
        "move_above left yellow_block red_block yellow_block_spot left_area overlap_area | "
        "grasp right purple_block purple_block_spot right_area",
        "move_above right purple_block pink_block purple_block_spot right_area overlap_area",
        "place left yellow_block red_block overlap_area",
        "place right purple_block pink_block overlap_area",
    )
    _succeeds("stackblock-4", 2, plan)


@pytest.mark.slow
def test_a_hand_waits_for_the_other_to_clear_out_before_working_past_it():
    # The left hand grasps a block in the overlap area, right of the tray, then parks it while
    # the right hand takes its block to the tray: the arms touched for 100 ticks.
    plan = _plan(
        "grasp left brown_block brown_block_spot left_area | "
        "grasp right orange_block orange_block_spot overlap_area",
        "move_to right orange_block orange_block_spot overlap_area tray overlap_area",
        "release right orange_block tray overlap_area",
        "move_above left brown_block orange_block brown_block_spot left_area overlap_area",
        "place left brown_block orange_block overlap_area | "
        "grasp right red_block red_block_spot overlap_area",
        "grasp left purple_block purple_block_spot overlap_area",
        "move_above right red_block brown_block red_block_spot overlap_area overlap_area",
        "place right red_block brown_block overlap_area",
        "move_above left purple_block red_block purple_block_spot overlap_area overlap_area",
        "place left purple_block red_block overlap_area | "
        "grasp right green_block green_block_spot right_area",
        "move_above right green_block purple_block green_block_spot right_area overlap_area",
        "place right green_block purple_block overlap_area",
    )
    _succeeds("stackblock-5", 0, plan)


@pytest.mark.slow
def test_the_bowl_is_pushed_round_the_banana_not_through_it():
    # The straight way from the bowl's spot to the table's centre passes 5 cm from the banana.
    plan = _plan(
        "grasp left apple apple_spot left_area | "
        "push right bowl bowl_spot right_area table_centre overlap_area",
        "move_above left apple bowl apple_spot left_area overlap_area",
        "place_in left apple bowl overlap_area | grasp right banana banana_spot right_area",
        "move_above right banana bowl banana_spot right_area overlap_area",
        "place_in right banana bowl overlap_area",
        "co_hold left right bowl table_centre overlap_area",
        "co_move_to left right bowl table_centre overlap_area serve_point overlap_area",
    )
    _succeeds("servefruit", 11, plan)


@pytest.mark.slow
def test_water_poured_beside_the_store_box_ends_in_the_target_cup():
    # The target cup stands 13 cm from the store box: poured from the side facing the arm's
    # base, the wrist came down on the box and the beads fell from 4 cm too high.
    plan = _plan(
        "grasp right blue_cup blue_cup_spot right_area",
        "pour right blue_cup yellow_cup right_area",
        "move_to right blue_cup blue_cup_spot right_area store_point right_area",
        "release right blue_cup store_point right_area",
        "grasp right yellow_cup yellow_cup_spot right_area",
        "move_to right yellow_cup yellow_cup_spot right_area serve_point right_area",
    )
    task, runner, judge = _succeeds("servewater", 6, plan)
    inside = sum(judge._in_cup(runner.world, task.target.target_cup, b) for b in runner.world.beads)
    assert inside >= len(runner.world.beads) * judge.BEADS_IN_SHARE


@pytest.mark.slow
def test_a_grasp_out_of_reach_is_reported_missed_though_the_weld_would_hold():
    from llmmap.simulate import simulator

    # The blue block stands at the table's left edge, 1.25 m from the right arm's base.
    plan = _plan("grasp right blue_block blue_block_spot right_area")
    report = simulator().simulate(one_block_task(ledge=True), plan)
    missed = [f for f in report.failures if "grasp of blue_block missed" in f]
    assert missed and missed[0].startswith("step 1 right:"), report.failures
    assert not report.success


@pytest.mark.slow
def test_an_apple_beside_the_arms_base_is_grasped_with_the_hand_leaning_towards_the_base():
    # The apple stands 19 cm in front of the right arm's base: the hand leaned sideways (about
    # a closing axis along the line to the base), fell 8 cm short and knocked it off the table.
    plan = _plan(
        "grasp left banana banana_spot left_area | "
        "push right bowl bowl_spot right_area table_centre overlap_area",
        "move_above left banana bowl banana_spot left_area overlap_area | "
        "grasp right apple apple_spot right_area",
        "place_in left banana bowl overlap_area",
        "move_above right apple bowl apple_spot right_area overlap_area",
        "place_in right apple bowl overlap_area",
        "co_hold left right bowl table_centre overlap_area",
        "co_move_to left right bowl table_centre overlap_area serve_point overlap_area",
    )
    _succeeds("servefruit", 12, plan)


@pytest.mark.slow
def test_an_apple_just_past_the_lean_distance_is_grasped_leaning_where_pointing_down_falls_short():
    # The apple stands 23 cm from the left arm's base, just past where a grasp leans: the IK
    # pointed the hand down with the elbow at its limit and the forearm through the shoulder,
    # which physics stopped: the hand came down tilted, 4 cm off, and pushed the apple away.
    plan = _plan(
        "grasp left apple apple_spot left_area",
        "move_above left apple bowl apple_spot left_area left_area",
        "place_in left apple bowl left_area",
        "grasp left banana banana_spot left_area",
        "move_above left banana bowl banana_spot left_area left_area",
        "place_in left banana bowl left_area",
        "push left bowl bowl_spot left_area table_centre overlap_area",
        "co_hold left right bowl table_centre overlap_area",
        "co_move_to left right bowl table_centre overlap_area serve_point overlap_area",
    )
    _succeeds("servefruit", 13, plan)


@pytest.mark.slow
def test_a_block_taken_leaning_beside_the_base_is_turned_so_the_arm_reaches_the_far_spot():
    # The right hand takes the white block 15 cm from its base, leaning, and brings it 0.7 m
    # across the table: leaning the same way there, the arm stopped 2.9 cm short.
    plan = _plan(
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
    _succeeds("stackblock-5", 6, plan)
