"""The `arms-cross` step rule: the rule itself, the optimal planner's proof under it, and the
rescheduling of deordered plans."""

from collections.abc import Iterator
from itertools import combinations
from pathlib import Path

import pytest

from llmmap.execute.executor import execute_problem
from llmmap.pddl.grounding import GroundAction, GroundTask, apply_step, ground, instantiate
from llmmap.pddl.model import Atom, Domain, Problem
from llmmap.pddl.parser import parse_domain, parse_problem
from llmmap.pipeline import plan_task
from llmmap.plan.model import PlanStats
from llmmap.plan.optimal import OptimalPlanner, SequentialPlanner
from llmmap.plan.parallel import FREE, ParallelRule, places_of
from llmmap.plan.partial_order import first_fault, interfere, plan_from_sequence
from llmmap.problem.initial_state import spot_name
from llmmap.tasks.registry import generate

from ..conftest import FIXTURES

PLAN_FIXTURES = Path(__file__).parent / "fixtures"

# arms_cross.pddl: the left hand carries b1 from y 0.30 to the drop point, the right hand b2
# from y 0.09 to the tray at y -0.20.  With the drop at 0.05 the left hand's move and release
# reach below 0.09 + 0.12, so they cannot run beside the right hand's grasp or move: free
# needs 3 steps (3 actions per hand), safe 4 (grasp || grasp; move; move || release; release).
ONE_EXTRA = {"b1_spot": 0.30, "drop": 0.05, "b2_spot": 0.09, "tray": -0.20}
# handover_two_blocks.pddl, with points where the stacking hand works over the pile's base.
HANDOVER_SCENES = [
    {"b1_spot": 0.35, "tray": 0.00, "hand1": 0.10, "b2_spot": -0.35},
    {"b1_spot": 0.35, "tray": 0.25, "hand1": 0.05, "b2_spot": -0.10},
    {"b1_spot": 0.30, "tray": -0.05, "hand1": 0.12, "b2_spot": -0.25},
]


# stack3_overlap.pddl: the right hand stacking onto a pile while the left hand brings b4 to
# the drop point; safe costs one or two steps here (free: 8).
STACK3_SCENES = [
    {
        "b1_spot": 0.14,
        "b4_spot": 0.35,
        "b2_spot": -0.17,
        "b3_spot": -0.32,
        "tray": 0.0,
        "drop": -0.02,
    },
    {
        "b1_spot": 0.37,
        "b4_spot": 0.11,
        "b2_spot": -0.39,
        "b3_spot": -0.24,
        "tray": 0.13,
        "drop": -0.04,
    },
    {
        "b1_spot": 0.14,
        "b4_spot": 0.2,
        "b2_spot": -0.18,
        "b3_spot": -0.19,
        "tray": 0.13,
        "drop": -0.02,
    },
]
# walk_two_hands.pddl: each hand visits the middle point m and comes back (free: 2 steps).
WALK_SCENES = [
    {"l0": 0.4, "l1": 0.2, "m": 0.0, "r1": -0.2, "r0": -0.4},
    {"l0": 0.3, "l1": 0.13, "m": 0.0, "r1": -0.15, "r0": -0.3},
]


def rule_for(
    y: dict[str, float], mode: str = "safe", things: tuple[str, ...] = ("b1", "b2")
) -> ParallelRule:
    return ParallelRule(mode=mode, y=y, things=frozenset(things))


def _problem(name: str) -> Problem:
    return parse_problem((FIXTURES / name).read_text())


def fewest_steps_by_search(domain: Domain, problem: Problem, rule: ParallelRule) -> int:
    """Breadth-first search over every step of at most one action per hand (the executor's
    rules and the arms rule): the true minimal makespan, by brute force."""
    task = ground(domain, problem)
    goal = frozenset(problem.goal)
    seen = {task.init}
    layer = [task.init]
    for depth in range(1, 30):
        following = []
        for state in layer:
            for step in _steps(task, state, rule):
                after = apply_step(state, step)
                if goal <= after:
                    return depth
                if after not in seen:
                    seen.add(after)
                    following.append(after)
        layer = following
    raise AssertionError("no plan within 30 steps")


def _steps(task: GroundTask, state: frozenset[Atom], rule: ParallelRule) -> Iterator[list]:
    applicable = [a for a in task.actions if a.pre <= state]
    for size in range(1, len(task.hands) + 1):
        for step in combinations(applicable, size):
            apart = all(not interfere(a, b) for a, b in combinations(step, 2))
            if apart and rule.crossing(step, state) is None:
                yield list(step)


def test_the_rule_from_a_scene_knows_every_point_and_the_mount_order():
    task = generate("stackblock-5", 0)
    rule = ParallelRule.from_scene(task.scene)
    assert rule.mode == "safe" and rule.safe and rule.hands == ("right", "left")
    block = task.scene.objects[0]
    assert rule.y[spot_name(block.name)] == block.position.y
    assert rule.y["tray"] == task.scene.point("tray").position.y
    assert block.name in rule.things
    assert not ParallelRule.from_scene(task.scene, "free").safe and not FREE.safe


def test_a_thing_known_only_by_its_box_is_placed_by_its_own_cell_lines():
    task = generate("stackblock-4", 0, cell="dual-nicol")
    seen = task.scene.objects[0]
    boxed = seen.model_copy(update={"position": None})
    scene = task.scene.model_copy(update={"objects": (boxed, *task.scene.objects[1:])})
    rule = ParallelRule.from_scene(scene)
    assert rule.hands == ("right2", "left2", "right1", "left1")
    # The generator drew the box through the two cell lines around the block.
    assert rule.y[spot_name(seen.name)] == pytest.approx(seen.position.y, abs=0.02)


def test_a_thing_resting_on_a_pile_is_where_the_pile_stands():
    state = {
        Atom("object_at_point", ("b1", "tray")),
        Atom("on", ("b2", "b1")),
        Atom("above", ("b3", "b2")),
    }
    places = places_of(state)
    assert places["b1"] == places["b2"] == places["b3"] == {"tray"}


def test_the_right_hand_high_and_the_left_hand_low_is_a_crossing(domain):
    """The issue's example: right grasps at y +0.09 while left moves to y -0.07."""
    problem = _problem("arms_cross.pddl")
    rule = rule_for({"b1_spot": 0.30, "drop": -0.07, "b2_spot": 0.09, "tray": -0.20})
    objects = problem.all_objects(domain)
    move = instantiate(
        domain,
        objects,
        domain.actions["move_to"],
        ("left", "b1", "b1_spot", "left_area", "drop", "overlap_area"),
    )
    grasp = instantiate(
        domain, objects, domain.actions["grasp"], ("right", "b2", "b2_spot", "overlap_area")
    )
    crossing = rule.crossing([move, grasp], problem.init)
    assert crossing is not None
    assert crossing.upper.hand == "left" and crossing.lower.hand == "right"
    assert crossing.upper.y == (-0.07, 0.30) and crossing.lower.y == (0.09,)
    assert "-0.160 m" in str(crossing)
    assert rule_for(rule.y, "free").crossing([move, grasp], problem.init) is None


def test_optimal_under_safe_costs_the_hand_computed_extra_step_and_proves_it(domain):
    problem = _problem("arms_cross.pddl")
    free = OptimalPlanner().solve(domain, problem, 30, rule_for(ONE_EXTRA, "free"))
    safe = OptimalPlanner().solve(domain, problem, 30, rule_for(ONE_EXTRA))
    assert (free.makespan, safe.makespan) == (3, 4)
    assert free.stats.parallel == "free" and safe.stats.parallel == "safe"
    assert safe.stats.makespan_optimal and safe.stats.makespan_lower_bound == 4
    assert execute_problem(domain, problem, safe, rule_for(ONE_EXTRA)).success
    report = execute_problem(domain, problem, free, rule_for(ONE_EXTRA))
    assert report.failure.rule == "arms-cross"
    assert fewest_steps_by_search(domain, problem, rule_for(ONE_EXTRA)) == 4


@pytest.mark.parametrize("y", HANDOVER_SCENES)
def test_optimal_under_safe_matches_brute_force_on_a_stacking_handover(domain, y):
    problem = _problem("handover_two_blocks.pddl")
    _matches_brute_force(domain, problem, rule_for(y))


@pytest.mark.parametrize("y", STACK3_SCENES)
def test_optimal_under_safe_matches_brute_force_where_a_block_rests_on_a_pile(domain, y):
    """Where move_above and place work is where the pile's base lies, which the encoding
    derives per step: without that derivation these plans cross the arms."""
    problem = _problem("stack3_overlap.pddl")
    _matches_brute_force(domain, problem, rule_for(y, things=("b1", "b2", "b3", "b4")))


@pytest.mark.parametrize("y", WALK_SCENES)
def test_a_class_whose_members_work_at_different_points_is_exact(y):
    """One class of `go` moves stands for moves from every point: the member that applies
    decides where the hand works."""
    domain = parse_domain((PLAN_FIXTURES / "walk_domain.pddl").read_text())
    problem = parse_problem((PLAN_FIXTURES / "walk_two_hands.pddl").read_text())
    free = OptimalPlanner().solve(domain, problem, 30)
    assert free.makespan == 2
    _matches_brute_force(domain, problem, ParallelRule(mode="safe", y=y))


def test_three_hands_in_mount_order_plan_exactly_under_safe():
    """The middle hand visits a (y 0.25) while the left one visits b (y 0.10): the arms would
    cross, so the optimal planner must order them, as brute force does."""
    domain = parse_domain((PLAN_FIXTURES / "walk_domain.pddl").read_text())
    problem = parse_problem((PLAN_FIXTURES / "walk_three_hands.pddl").read_text())
    y = {"r0": -0.4, "m0": 0.0, "a": 0.25, "b": 0.10, "l0": 0.4}
    rule = ParallelRule(mode="safe", hands=("right", "middle", "left"), y=y)
    assert OptimalPlanner().solve(domain, problem, 30).makespan == 2
    _matches_brute_force(domain, problem, rule)


def _matches_brute_force(domain: Domain, problem: Problem, rule: ParallelRule) -> None:
    plan = OptimalPlanner().solve(domain, problem, 60, rule)
    report = execute_problem(domain, problem, plan, rule)
    assert report.success, report.failure
    assert plan.stats.makespan_optimal
    assert plan.makespan == fewest_steps_by_search(domain, problem, rule)


def test_the_sequential_planner_needs_no_arms_rule(domain):
    problem = _problem("arms_cross.pddl")
    plan = SequentialPlanner().solve(domain, problem, 30, rule_for(ONE_EXTRA))
    assert plan.makespan == 6 and plan.stats.parallel == "safe"


def _sequence(domain: Domain, problem: Problem) -> list[GroundAction]:
    objects = problem.all_objects(domain)
    plan = SequentialPlanner().solve(domain, problem, 30)
    return [instantiate(domain, objects, domain.actions[a.action], a.args) for a in plan.actions]


@pytest.mark.parametrize(
    ("name", "y"),
    [("arms_cross.pddl", ONE_EXTRA), *(("handover_two_blocks.pddl", y) for y in HANDOVER_SCENES)],
)
def test_deordering_under_safe_schedules_crossing_arms_apart(domain, name, y):
    problem = _problem(name)
    sequence = _sequence(domain, problem)
    stats = PlanStats(planner="test", planner_s=0.0)
    rule = rule_for(y)
    free = plan_from_sequence(sequence, stats)
    safe = plan_from_sequence(sequence, stats, rule, problem.init)
    assert execute_problem(domain, problem, safe, rule).success
    assert safe.makespan >= free.makespan
    assert execute_problem(domain, problem, free).success


def test_first_fault_names_the_crossing_under_safe_only(domain):
    problem = _problem("arms_cross.pddl")
    plan = OptimalPlanner().solve(domain, problem, 30, rule_for(ONE_EXTRA, "free"))
    objects = problem.all_objects(domain)
    steps = [
        [instantiate(domain, objects, domain.actions[a.action], a.args) for a in step]
        for step in plan.steps
    ]
    assert first_fault(problem.init, problem.goal, steps) is None
    fault = first_fault(problem.init, problem.goal, steps, rule_for(ONE_EXTRA))
    assert fault is not None and "the arms would cross" in fault


def _action(name: str, hands: tuple[str, ...], *points: str) -> GroundAction:
    return GroundAction(name, (*hands, *points), hands, frozenset(), frozenset(), frozenset())


def test_three_hands_keep_apart_in_mount_order_and_a_joint_skill_has_no_partner_in_it():
    rule = ParallelRule(
        mode="safe", hands=("h1", "h2", "h3"), y={"p": 0.0, "near": 0.05, "far": 0.3}
    )
    joint = _action("co_hold", ("h1", "h2"), "p")
    assert rule.crossing([joint, _action("go", ("h3",), "far")], frozenset()) is None
    crossing = rule.crossing([joint, _action("go", ("h3",), "near")], frozenset())
    assert (crossing.lower.hand, crossing.upper.hand) == ("h2", "h3")
    # The middle hand idles: the outer two still may not come closer than the clearance.
    apart = [_action("go", ("h1",), "p"), _action("go", ("h3",), "near")]
    assert rule.crossing(apart, frozenset()).lower.hand == "h1"
    # Mount order matters: h1 working left of h3 crosses even when far apart.
    swapped = [_action("go", ("h1",), "far"), _action("go", ("h3",), "p")]
    assert rule.crossing(swapped, frozenset()) is not None


@pytest.mark.parametrize("family", ["servewater", "servefruit", "stackblock-4", "stackblock-5"])
def test_optimal_plans_of_the_paper_families_under_safe_pass_the_executor(family):
    task = generate(family, 1)
    safe = plan_task(task, parallel="safe")
    free = plan_task(task, parallel="free")
    assert safe.report.success, safe.report.failure
    assert safe.plan.stats.makespan_optimal and safe.plan.stats.parallel == "safe"
    assert safe.plan.makespan >= free.plan.makespan
