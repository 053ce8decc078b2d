"""ServeWater plans that failed in the simulator (issue 9), each run as the optimal planner
returned it under `--parallel safe`: the goal holds and the arms never touch."""

from __future__ import annotations

import pytest

from tests.simulate.test_motions import _plan, _succeeds

# Both hands grasp a cup at once and meet at the handover points; one pours into the cup the
# other holds, which it grasped from the side; the filled cup is served, the other stored.
POUR_INTO_THE_HELD_CUP = {
    # servewater 8: the yellow cup stands right in front of the left arm's base; the level hand
    # came at it with the wrist down at the table, strayed into the cup and knocked it over:
    # the pour then went into a cup held on its side, 1872 ticks of arm-arm contact.  Once it
    # held the cup, it gave it back from the serve point while the other hand stored its cup.
    8: (
        "grasp left yellow_cup yellow_cup_spot left_area | "
        "grasp right blue_cup blue_cup_spot right_area",
        "move_to left yellow_cup yellow_cup_spot left_area handover_1 overlap_area | "
        "move_to right blue_cup blue_cup_spot right_area handover_2 overlap_area",
        "pour right blue_cup yellow_cup overlap_area",
        "move_to left yellow_cup handover_1 overlap_area serve_point left_area | "
        "move_to right blue_cup handover_2 overlap_area store_point right_area",
        "release right blue_cup store_point right_area",
    ),
    # servewater 13: the yellow cup 18 cm from the right arm's base; the wrist on the table
    # kept the fingers 37 cm from the cup, then 332 ticks of contact in the pour.
    13: (
        "grasp left blue_cup blue_cup_spot left_area | "
        "grasp right yellow_cup yellow_cup_spot right_area",
        "move_to left blue_cup blue_cup_spot left_area handover_1 overlap_area | "
        "move_to right yellow_cup yellow_cup_spot right_area handover_2 overlap_area",
        "pour left blue_cup yellow_cup overlap_area",
        "move_to left blue_cup handover_1 overlap_area store_point left_area",
        "release left blue_cup store_point left_area | "
        "move_to right yellow_cup handover_2 overlap_area serve_point overlap_area",
    ),
    # servewater 17: the yellow cup far out on the left; the wrist on the table kept the
    # fingers 10 cm over the grasp, which missed by 3.9 cm, then 82 ticks of contact.
    17: (
        "grasp left yellow_cup yellow_cup_spot left_area | "
        "grasp right blue_cup blue_cup_spot right_area",
        "move_to left yellow_cup yellow_cup_spot left_area handover_1 overlap_area | "
        "move_to right blue_cup blue_cup_spot right_area handover_2 overlap_area",
        "pour right blue_cup yellow_cup overlap_area",
        "release left yellow_cup handover_1 overlap_area | "
        "move_to right blue_cup handover_2 overlap_area store_point right_area",
        "release right blue_cup store_point right_area",
        "grasp right yellow_cup handover_1 overlap_area",
        "move_to right yellow_cup handover_1 overlap_area serve_point right_area",
    ),
}


@pytest.mark.slow
@pytest.mark.parametrize("seed", sorted(POUR_INTO_THE_HELD_CUP))
def test_a_cup_grasped_from_the_side_is_filled_and_served_without_the_arms_touching(seed):
    task, runner, judge = _succeeds("servewater", seed, _plan(*POUR_INTO_THE_HELD_CUP[seed]))
    target = task.target.target_cup
    inside = sum(judge._in_cup(runner.world, target, b) for b in runner.world.beads)
    assert inside >= len(runner.world.beads) * judge.BEADS_IN_SHARE
    # Grasped from the side, the cup stayed upright in the hand all the way to the human.
    assert judge.tilt(runner.world, target) < judge.TOPPLE_ANGLE


@pytest.mark.slow
def test_a_cup_stored_beside_the_arms_base_stays_on_the_store_point():
    # servewater 3: the store box stands 14 cm in front of the left arm's base.  Tipped back
    # quickly after the pour, the arm's redundant joints drifted until its shoulder housing
    # came round onto the stored cup and pushed it 5.6 cm off the store point.
    plan = _plan(
        "grasp right blue_cup blue_cup_spot right_area",
        "move_to right blue_cup blue_cup_spot right_area handover_1 overlap_area",
        "release right blue_cup handover_1 overlap_area",
        "grasp left blue_cup handover_1 overlap_area",
        "move_to left blue_cup handover_1 overlap_area store_point left_area",
        "pour left blue_cup yellow_cup left_area",
        "release left blue_cup store_point left_area",
        "grasp left yellow_cup yellow_cup_spot left_area",
        "move_to left yellow_cup yellow_cup_spot left_area serve_point left_area",
    )
    task, runner, judge = _succeeds("servewater", 3, plan)
    stored = runner.world.pose("blue_cup")[0]
    store = task.scene.point("store_point").position
    assert abs(stored[0] - store.x) < judge.POINT_TOL and abs(stored[1] - store.y) < judge.POINT_TOL
    assert judge.tilt(runner.world, "blue_cup") < judge.TOPPLE_ANGLE


@pytest.mark.slow
def test_a_cup_grasped_between_the_handover_points_is_filled_without_the_arms_touching():
    # servewater 1: the cups were left at the two handover points, 14 cm apart, and the left
    # hand takes the yellow one, at the right arm's point, from the side for the right hand to
    # pour into.  Coming at it straight from its base, the level hand swept the blue cup at
    # the other point over (and, turned but too near, its wrist came down on that cup's rim
    # and it took its own cup 4 cm high, the fingers where the pouring wrist then touched
    # them); idle while the right hand took the blue cup, it parked the yellow one in front
    # of its own base (short of reach, and out of the pouring arm's reach: 0 of 12 beads);
    # after the pour it parked it through the right hand.
    plan = _plan(
        "grasp left blue_cup blue_cup_spot left_area | "
        "grasp right yellow_cup yellow_cup_spot right_area",
        "move_to left blue_cup blue_cup_spot left_area handover_1 overlap_area | "
        "move_to right yellow_cup yellow_cup_spot right_area handover_2 overlap_area",
        "release left blue_cup handover_1 overlap_area | "
        "release right yellow_cup handover_2 overlap_area",
        "grasp left yellow_cup handover_2 overlap_area",
        "grasp right blue_cup handover_1 overlap_area",
        "pour right blue_cup yellow_cup overlap_area",
        "move_to right blue_cup handover_1 overlap_area store_point right_area",
        "move_to left yellow_cup handover_2 overlap_area serve_point left_area | "
        "release right blue_cup store_point right_area",
    )
    task, runner, judge = _succeeds("servewater", 1, plan)
    target = task.target.target_cup
    inside = sum(judge._in_cup(runner.world, target, b) for b in runner.world.beads)
    assert inside >= len(runner.world.beads) * judge.BEADS_IN_SHARE
