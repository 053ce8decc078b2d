"""Three hands (llmmap.scene.cells.three_arm_cell): the optimal planner's makespan against a
brute-force search over parallel steps, written here without the planner's encoding."""

from itertools import combinations
from pathlib import Path

import pytest

from llmmap.execute.executor import execute_problem
from llmmap.pddl.grounding import GroundAction, apply_step, ground
from llmmap.pddl.parser import parse_problem
from llmmap.plan.landmarks import busiest_hand
from llmmap.plan.optimal import OptimalPlanner
from llmmap.plan.parallel import ParallelRule
from llmmap.plan.relaxed import relaxed_layers
from llmmap.scene.cells import shipped_cell
from llmmap.scene.model import Human, Position, Scene

FIXTURES = Path(__file__).parent / "fixtures"
SHARED_FIXTURES = Path(__file__).parents[1] / "fixtures"
RELAY = parse_problem((FIXTURES / "three_hands_relay.pddl").read_text())
BOWL = parse_problem((SHARED_FIXTURES / "three_hands_bowl.pddl").read_text())
# Where the relay's points lie along y (the fixture's header), and the arms in mount order.
RELAY_Y = {"b1_spot": 0.7, "ho_left": 0.3, "b2_spot": 0.0, "ho_right": -0.3, "tray": -0.7}
MOUNT_ORDER = ("right", "middle", "left")  # y -0.6, 0.0, 0.6: the robot's right first


def safe_rule(clearance=0.12):
    return ParallelRule(
        mode="safe", clearance=clearance, hands=MOUNT_ORDER, y=RELAY_Y, things={"b1", "b2"}
    )


def steps_from(state, actions, rule):
    """Every non-empty step of the executor's rules: actions applicable now, each hand in at
    most one, none deleting what another needs or adds, and (under safe) no arms crossing."""
    ready = [a for a in actions if a.pre <= state]

    def extend(start, chosen, busy):
        if chosen and rule.crossing(chosen, state) is None:
            yield tuple(chosen)
        for k in range(start, len(ready)):
            a = ready[k]
            if busy & set(a.hands) or any(interfere(a, b) for b in chosen):
                continue
            yield from extend(k + 1, [*chosen, a], busy | set(a.hands))

    yield from extend(0, [], set())


def interfere(a: GroundAction, b: GroundAction) -> bool:
    return bool(a.delete & (b.pre | b.add) or b.delete & (a.pre | a.add))


def brute_force_makespan(problem, domain, rule, cap=20):
    """The fewest parallel steps to the goal, by breadth-first search over whole states."""
    task = ground(domain, problem)
    goal = frozenset(problem.goal)
    layer, seen = {frozenset(problem.init)}, {frozenset(problem.init)}
    for depth in range(cap + 1):
        if any(goal <= s for s in layer):
            return depth
        following = set()
        for state in layer:
            for step in steps_from(state, task.actions, rule):
                after = apply_step(state, list(step))
                if after not in seen:
                    seen.add(after)
                    following.add(after)
        layer = following
    return None


@pytest.mark.parametrize(
    ("rule", "steps"),
    [(ParallelRule(), 12), (safe_rule(), 12), (safe_rule(0.35), 13)],
    ids=["free", "safe", "safe-wide"],
)
def test_the_planner_matches_brute_force_on_three_hands(domain, rule, steps):
    expected = brute_force_makespan(RELAY, domain, rule)
    assert expected == steps  # a wide clearance costs the relay a step: a handover waits
    plan = OptimalPlanner().solve(domain, RELAY, 60, rule)
    assert plan.makespan == expected and plan.stats.makespan_optimal
    assert execute_problem(domain, RELAY, plan, rule).success
    # All three hands work: the block passes left -> middle -> right.
    assert {h for a in plan.actions for h in a.hands} == {"left", "middle", "right"}


def test_the_relay_needs_twelve_steps_by_brute_force(domain):
    # Worked by hand: nine steps carry b1 through two handovers to the tray; only the right
    # hand reaches the tray, and it can stack b2 (grasp, move_above, place) only after that.
    assert brute_force_makespan(RELAY, domain, ParallelRule()) == 12


def test_every_two_hands_are_partners_once_in_cell_order():
    pairs = sorted(a.args for a in RELAY.init if a.predicate == "partners")
    assert pairs == list(combinations(("left", "middle", "right"), 2))


def test_the_planner_matches_brute_force_where_two_of_three_hands_lift_together(domain):
    task = ground(domain, BOWL)
    # The delete relaxation needs three steps; the right hand alone can take the apple from
    # its spot, and then it must help lift the bowl: four.
    assert relaxed_layers(task.actions, task.init).depth(task.goal) == 3
    assert brute_force_makespan(BOWL, domain, ParallelRule()) == 4
    plan = OptimalPlanner().solve(domain, BOWL, 60)
    assert plan.makespan == 4 and plan.stats.makespan_optimal
    (hold,) = plan.steps[-1]
    assert hold.action == "co_hold" and hold.hands == ("middle", "right")


def test_a_joint_skill_counts_for_both_its_hands_in_the_busiest_hand_bound(domain):
    task = ground(domain, BOWL)
    index = {str(a): i for i, a in enumerate(task.actions)}
    hold = index["(co_hold middle right bowl ho_right right_overlap_area)"]
    grasp = index["(grasp right apple apple_spot right_area)"]
    push = index["(push middle bowl bowl_spot left_overlap_area ho_right right_overlap_area)"]
    # Landmarks of one action each: the right hand must do two of them, the middle two.
    assert busiest_hand(task, [frozenset({hold}), frozenset({grasp})]) == 2
    assert busiest_hand(task, [frozenset({hold}), frozenset({push})]) == 2
    assert busiest_hand(task, [frozenset({grasp}), frozenset({push})]) == 1


def test_the_scene_gives_the_three_arms_in_mount_order():
    cell = shipped_cell("three-arm")
    scene = Scene(
        table=cell.table,
        cell=cell.cell,
        objects=(),
        points=(),
        human=Human(position=Position(x=1.25, y=0.0)),
    )
    assert ParallelRule.from_scene(scene).hands == MOUNT_ORDER


@pytest.mark.parametrize(("clearance", "steps"), [(0.12, 4), (0.45, 5)])
def test_a_joint_skill_under_safe_matches_brute_force(domain, clearance, steps):
    # The middle hand pushes the bowl (y 0.3 -> -0.3) while the right one grasps the apple
    # (y -0.7): 0.4 m apart, too close under a 0.45 m clearance, so one of them waits a step.
    y = {"bowl_spot": 0.3, "ho_right": -0.3, "apple_spot": -0.7}
    rule = ParallelRule(
        mode="safe", clearance=clearance, hands=MOUNT_ORDER, y=y, things={"bowl", "apple"}
    )
    assert brute_force_makespan(BOWL, domain, rule) == steps
    plan = OptimalPlanner().solve(domain, BOWL, 60, rule)
    assert plan.makespan == steps and plan.stats.makespan_optimal
    assert execute_problem(domain, BOWL, plan, rule).success
