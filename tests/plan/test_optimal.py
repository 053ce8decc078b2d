import dataclasses
import os
import subprocess
import sys
import time
from itertools import combinations
from pathlib import Path

import pytest

from llmmap.domain import bimanual_domain
from llmmap.errors import PlannerCrashed, PlannerTimeout, Unsolvable
from llmmap.execute.executor import execute_problem
from llmmap.pddl.grounding import ground, instantiate
from llmmap.pddl.model import Atom, Problem
from llmmap.pddl.parser import parse_domain, parse_problem
from llmmap.pipeline import problem_name
from llmmap.plan import optimal
from llmmap.plan.elimination import drop_redundant_actions
from llmmap.plan.model import ParallelPlan, PlanStats
from llmmap.plan.optimal import OptimalPlanner, SequentialPlanner
from llmmap.plan.parallel import ParallelRule
from llmmap.plan.partial_order import plan_from_sequence
from llmmap.plan.planners import get_planner
from llmmap.problem.writer import get_writer
from llmmap.tasks.registry import generate

from .test_elimination import DETOUR_STEPS, steps_of

FIXTURES = Path(__file__).parent / "fixtures"
SHARED_FIXTURES = Path(__file__).parents[1] / "fixtures"


def _problem(name: str) -> Problem:
    folder = SHARED_FIXTURES if (SHARED_FIXTURES / name).exists() else FIXTURES
    return parse_problem((folder / name).read_text())


def _check(problem: Problem, plan: ParallelPlan) -> None:
    domain = bimanual_domain()
    report = execute_problem(domain, problem, plan)
    assert report.success, report.failure
    assert plan.stats.makespan_lower_bound <= plan.makespan


# name, optimal makespan, fewest actions at that makespan; all by hand:
# - handover_two_blocks: the right hand brings b2 to the overlap (3 steps) while the left puts
#   b1 on the tray; then the left hand stacks b2 (3 steps).
# - handover_assignment: see the fixture.
# - stack4_1pile: the tray is on the left, so the left hand grasps, carries and lets go of every
#   block (12 actions, one per step); the right hand hands over the two blocks on its side.
KNOWN = [
    ("handover_two_blocks.pddl", 6, 9),
    ("handover_assignment.pddl", 6, 12),
    ("stack4_1pile.pddl", 12, 18),
]


@pytest.mark.parametrize(("name", "makespan", "actions"), KNOWN)
def test_optimal_finds_and_proves_the_known_optimum(name, makespan, actions):
    problem = _problem(name)
    plan = OptimalPlanner().solve(bimanual_domain(), problem, timeout=60)
    _check(problem, plan)
    assert plan.makespan == makespan
    assert plan.stats.makespan_optimal
    assert plan.stats.makespan_lower_bound == makespan
    assert len(plan.actions) == actions and plan.stats.actions_minimal
    assert plan.stats.planner == "optimal" and plan.stats.planner_s > 0


@pytest.mark.parametrize(
    ("name", "actions"), [("handover_two_blocks.pddl", 9), ("handover_assignment.pddl", 12)]
)
def test_sequential_finds_the_fewest_actions_one_per_step(name, actions):
    problem = _problem(name)
    plan = SequentialPlanner().solve(bimanual_domain(), problem, timeout=60)
    _check(problem, plan)
    assert plan.makespan == actions == len(plan.actions)
    assert all(len(step) == 1 for step in plan.steps)
    assert plan.stats.makespan_optimal and plan.stats.planner == "sequential"
    assert plan.stats.actions_minimal


def test_deordering_a_shortest_sequential_plan_is_worse_than_the_optimum():
    domain, problem = bimanual_domain(), _problem("handover_assignment.pddl")
    objects = problem.all_objects(domain)
    # A shortest plan (12 actions) in which the left hand moves b2: deordering keeps each hand's
    # chain, so the left hand's nine actions stay in sequence.
    text = """
        grasp right b1 b1_spot right_area
        move_to right b1 b1_spot right_area handover overlap_area
        release right b1 handover overlap_area
        grasp left b2 b2_spot overlap_area
        move_to left b2 b2_spot overlap_area mid overlap_area
        release left b2 mid overlap_area
        grasp left b3 b3_spot left_area
        move_to left b3 b3_spot left_area shelf left_area
        release left b3 shelf left_area
        grasp left b1 handover overlap_area
        move_to left b1 handover overlap_area tray left_area
        release left b1 tray left_area"""
    calls = [line.split() for line in text.strip().splitlines()]
    sequence = [instantiate(domain, objects, domain.actions[c[0]], tuple(c[1:])) for c in calls]
    deordered = plan_from_sequence(sequence, PlanStats(planner="hand", planner_s=0.0))
    _check(problem, deordered)
    shortest = SequentialPlanner().solve(domain, problem, timeout=60)
    optimal = OptimalPlanner().solve(domain, problem, timeout=60)
    assert len(sequence) == shortest.makespan
    assert deordered.makespan == 9 > optimal.makespan == 6


def test_an_unreachable_goal_is_proven_unsolvable():
    with pytest.raises(Unsolvable, match="unreachable"):
        OptimalPlanner().solve(bimanual_domain(), _problem("unreachable_block.pddl"), timeout=10)


def test_a_goal_of_facts_that_never_hold_together_is_proven_unsolvable():
    problem = _problem("handover_two_blocks.pddl")
    both_held = (Atom("lifting", ("b1", "left")), Atom("lifting", ("b2", "left")))
    with pytest.raises(Unsolvable, match="never hold together"):
        OptimalPlanner().solve(bimanual_domain(), dataclasses.replace(problem, goal=both_held), 10)


@pytest.mark.parametrize("planner", [OptimalPlanner, SequentialPlanner])
def test_a_goal_no_pair_test_refutes_stops_at_the_horizon_cap(planner):
    problem = _problem("three_cycle.pddl")
    with pytest.raises(Unsolvable, match="up to 10 steps"):
        planner(max_horizon=10).solve(bimanual_domain(), problem, timeout=30)


def test_a_goal_that_holds_already_needs_no_step():
    problem = _problem("handover_two_blocks.pddl")
    done = dataclasses.replace(problem, goal=(Atom("is_free", ("b1",)),))
    plan = OptimalPlanner().solve(bimanual_domain(), done, timeout=10)
    assert plan.makespan == 0 and plan.stats.makespan_optimal


def test_clingo_failing_to_load_the_program_is_a_planner_crash(monkeypatch):
    """clingo reads the program in a thread of its own: what it raises there must come out
    where the control is used, as a crash report, not be lost with the thread."""
    real_encode = optimal.encode

    def garbled(*args, **kwargs):
        return dataclasses.replace(real_encode(*args, **kwargs), facts="class(0")

    monkeypatch.setattr(optimal, "encode", garbled)
    problem = _problem("handover_two_blocks.pddl")
    with pytest.raises(PlannerCrashed, match="clingo failed"):
        OptimalPlanner().solve_here(bimanual_domain(), problem, timeout=10)


def test_a_tiny_time_limit_times_out_or_flags_the_plan_as_not_optimal():
    problem = _problem("stack5_2piles.pddl")
    try:
        plan = OptimalPlanner().solve(bimanual_domain(), problem, timeout=0.05)
    except PlannerTimeout:
        return
    _check(problem, plan)
    assert not plan.stats.makespan_optimal


def test_registered_and_free_of_unified_planning():
    assert isinstance(get_planner("optimal"), OptimalPlanner)
    assert isinstance(get_planner("sequential"), SequentialPlanner)
    code = "import sys, llmmap.plan.optimal; sys.exit('unified_planning' in sys.modules)"
    assert subprocess.run([sys.executable, "-c", code]).returncode == 0


@pytest.mark.slow
@pytest.mark.parametrize(
    ("name", "makespan"),
    [("stack5_1pile.pddl", 15), ("stack5_2piles.pddl", 15), ("stack8_2piles.pddl", 24)],
)
def test_stacking_is_proven_optimal(name, makespan):
    # Every block passes through the left hand (grasp, carry, let go) since the tray is on the
    # left: three steps per block, which the optimum meets.
    problem = _problem(name)
    plan = OptimalPlanner().solve(bimanual_domain(), problem, timeout=120)
    _check(problem, plan)
    assert plan.makespan == makespan and plan.stats.makespan_optimal


class _FakeSolver:
    """Stands for StepSolver in the search over horizons: its `solve` says what each gives."""

    conflicts = 0

    def __init__(self, *args):
        pass

    def grow(self, horizon):
        pass


def test_a_plan_found_by_a_longer_probe_is_not_claimed_optimal(monkeypatch):
    # A solver for which the horizons up to 5 never finish: the planner probes a longer
    # horizon, finds a plan there and, with the shorter ones unsettled, returns it unproven.
    domain, problem = bimanual_domain(), _problem("handover_two_blocks.pddl")
    objects = problem.all_objects(domain)
    known = OptimalPlanner().solve(domain, problem, timeout=60)
    steps = [
        [instantiate(domain, objects, domain.actions[a.action], a.args) for a in step]
        for step in known.steps
    ]

    class Stuck(_FakeSolver):
        def solve(self, horizon, until, conflicts=None):
            if horizon >= len(steps):
                return optimal.Outcome.SAT, steps
            time.sleep(max(0.0, until - time.monotonic()))
            return optimal.Outcome.UNKNOWN, None

    monkeypatch.setattr(optimal, "StepSolver", Stuck)
    plan = OptimalPlanner().solve(domain, problem, timeout=1.0)
    _check(problem, plan)
    assert plan.makespan == 6 and not plan.stats.makespan_optimal
    assert plan.stats.makespan_lower_bound < 6


def test_a_horizon_is_left_for_a_probe_after_as_many_conflicts_as_the_search_met(monkeypatch):
    # Counted in conflicts, not seconds, so the same search on a slow machine as on a fast
    # one.  A solver with plans from 12 steps on, that spends every conflict it is given
    # without an answer below that, and proves a horizon below that when given no limit.
    domain, problem = bimanual_domain(), _problem("handover_two_blocks.pddl")
    calls: list[tuple[int, int | None]] = []

    class Spends(_FakeSolver):
        def solve(self, horizon, until, conflicts=None):
            calls.append((horizon, conflicts))
            if horizon >= 12:
                return optimal.Outcome.SAT, [[] for _ in range(horizon)]
            if conflicts is None:
                return optimal.Outcome.UNSAT, None
            self.conflicts += conflicts
            return optimal.Outcome.UNKNOWN, None

    monkeypatch.setattr(optimal, "StepSolver", Spends)
    OptimalPlanner(fewest_share=0).solve_here(domain, problem, timeout=60)
    limited = [(h, c) for h, c in calls if c is not None]
    least = optimal.PROBE_MIN_CONFLICTS
    # Each call gets the conflicts of all before it: the lowest horizon, then a longer probe.
    assert [c for _, c in limited] == [least, least, 2 * least, 4 * least, 8 * least, 16 * least]
    lowest, probes = {h for h, _ in limited[0::2]}, [h for h, _ in limited[1::2]]
    assert len(lowest) == 1 and probes == sorted(set(probes)) and probes[-1] >= 12
    # With a plan known, the horizons below it are searched to the end, and 12 proven least.
    assert calls[len(limited) :] == [(h, None) for h in range(lowest.pop(), 13)]


@pytest.mark.parametrize("hard_from", [0, optimal.HARD_SEARCH_CONFLICTS])
def test_clasp_simplifies_the_clauses_only_in_a_long_search_and_the_optimum_stays(
    monkeypatch, hard_from
):
    # From 0 conflicts every call counts as hard: the same proven makespan and actions as
    # the default search, which is planned first (a forked child would see the patch too).
    domain, problem = bimanual_domain(), _problem("stack4_2piles.pddl")
    known = OptimalPlanner().solve(domain, problem, timeout=60)
    monkeypatch.setattr(optimal, "HARD_SEARCH_CONFLICTS", hard_from)
    kept: list[object] = []
    plan = OptimalPlanner().solve_here(domain, problem, timeout=60, keep=kept)
    solver = next(k for k in kept if isinstance(k, optimal.StepSolver))
    assert solver.simplifying == (hard_from == 0)
    assert solver.ctl.configuration.sat_prepro.startswith("2" if hard_from == 0 else "no")
    _check(problem, plan)
    assert plan.makespan == known.makespan and plan.stats.makespan_optimal
    assert sum(map(len, plan.steps)) == sum(map(len, known.steps)) and plan.stats.actions_minimal


@pytest.mark.parametrize("name", ["handover_two_blocks.pddl", "stack4_2piles.pddl"])
def test_the_clash_groups_cover_every_interfering_pair_that_may_meet(name):
    # The encoding lists only the interfering pairs of actions on different hands whose
    # preconditions may hold together; every pair the executor forbids is one of those,
    # forbidden by the one-action-per-hand rule, or never applicable together.
    prepared = optimal.prepare(bimanual_domain(), _problem(name))
    actions = prepared.task.actions
    covered = {
        (d, u)
        for _, ds, us in optimal._clashes(prepared.task, prepared.reach)
        for d in ds
        for u in us
    }
    for i, a in enumerate(actions):
        for j, b in enumerate(actions):
            if not a.delete & (b.pre | b.add) or i == j or set(a.hands) & set(b.hands):
                continue
            if prepared.reach.consistent(a.pre | b.pre):
                assert (i, j) in covered, (str(a), str(b))


def test_a_solver_stuck_where_clingo_cannot_be_interrupted_is_killed_at_the_limit(monkeypatch):
    def hangs(*args):
        time.sleep(60)

    monkeypatch.setattr(optimal, "analyse", hangs)
    start = time.monotonic()
    with pytest.raises(PlannerTimeout, match="1 s limit"):
        OptimalPlanner().solve(bimanual_domain(), _problem("handover_two_blocks.pddl"), 1.0)
    assert time.monotonic() - start < 2.0


def test_action_classes_merge_moves_from_anywhere_and_never_two_applicable_actions():
    prepared = optimal.prepare(bimanual_domain(), _problem("stack4_2piles.pddl"))
    actions = prepared.task.actions
    classes = optimal.action_classes(prepared)
    members = [i for c in classes for i in c.members]
    assert sorted(members) == list(range(len(actions)))  # each action in exactly one class
    assert len(classes) < len(actions) / 2
    for c in classes:
        group = [actions[i] for i in c.members]
        assert len({(a.name, a.hands, a.add) for a in group}) == 1
        for a, b in combinations(group, 2):
            assert not prepared.reach.consistent(a.pre | b.pre), (str(a), str(b))
    # A move of an object to a point is one class, whichever point it comes from.
    moves = [c for c in classes if actions[c.members[0]].name == "move_to"]
    assert any(len({actions[i].args[2] for i in c.members}) > 1 for c in moves)


def test_any_strips_domain_with_no_hands_is_planned_optimally():
    # Truck 1 alone must load k1, drive to b, load k2, drive to c, unload k1, drive to d and
    # unload k2: seven steps, while truck 2 carries k3 from d to a beside it; 12 actions.
    domain = parse_domain((FIXTURES / "logistics_domain.pddl").read_text())
    problem = parse_problem((FIXTURES / "logistics_two_trucks.pddl").read_text())
    plan = OptimalPlanner().solve(domain, problem, timeout=30)
    assert execute_problem(domain, problem, plan).success
    assert plan.makespan == 7 and plan.stats.makespan_optimal
    assert len(plan.actions) == 12 and plan.stats.actions_minimal
    assert any(len(step) > 1 for step in plan.steps)  # the trucks work at once


def test_the_fewest_actions_are_claimed_only_when_proven_within_the_conflicts(monkeypatch):
    # stack5_2piles: the makespan search's plan has 24 actions, the fewest at 15 steps are 21,
    # and proving that takes core-guided search about a thousand conflicts.
    problem = _problem("stack5_2piles.pddl")
    plan = OptimalPlanner().solve_here(bimanual_domain(), problem, timeout=60)
    assert (plan.makespan, len(plan.actions), plan.stats.actions_minimal) == (15, 21, True)
    monkeypatch.setattr(optimal, "FEWEST_MIN_CONFLICTS", 1)
    cut = OptimalPlanner(fewest_share=1e-9).solve_here(bimanual_domain(), problem, timeout=60)
    _check(problem, cut)
    assert cut.makespan == 15 and cut.stats.makespan_optimal
    assert not cut.stats.actions_minimal


def _record_minimising_calls(monkeypatch) -> list[tuple[str, int | None, object, bool]]:
    """Record each call of the fewest-actions search: strategy, conflict limit, outcome, and
    whether it found a plan."""
    calls: list[tuple[str, int | None, object, bool]] = []
    solve = optimal.StepSolver.solve

    def recording(self, horizon, deadline, conflicts=None):
        outcome, steps = solve(self, horizon, deadline, conflicts)
        if self.minimising:
            strategy = str(self.ctl.configuration.solver.opt_strategy).split(",")[0]
            calls.append((strategy, conflicts, outcome, steps is not None))
        return outcome, steps

    monkeypatch.setattr(optimal.StepSolver, "solve", recording)
    return calls


def _stack_with_least_budget(monkeypatch, least: int):
    """Plan stack5_2piles with `least` as the least fewest-actions budget and 50 times the
    makespan search's conflicts as the budget; return the plan and the minimising calls."""
    calls = _record_minimising_calls(monkeypatch)
    monkeypatch.setattr(optimal, "FEWEST_MIN_CONFLICTS", least)
    problem = _problem("stack5_2piles.pddl")
    plan = OptimalPlanner(fewest_share=50.0).solve_here(bimanual_domain(), problem, timeout=60)
    _check(problem, plan)
    return plan, calls


def test_the_fewest_actions_search_spends_little_once_it_stops_finding_fewer(monkeypatch):
    # The core-guided proof gets its share of the least budget for the program's size, however
    # many conflicts the makespan search met; branch-and-bound then runs in rounds, each asking
    # for fewer actions than the best plan so far within what the makespan search took to
    # find its plan, and stops after a round that finds none, far inside the budget of 50
    # times the makespan search's conflicts.
    plan, calls = _stack_with_least_budget(monkeypatch, 40)
    assert (plan.makespan, len(plan.actions)) == (15, 21) and plan.stats.makespan_optimal
    assert calls[0][:2] == ("usc", 30)  # 0.75 of the least budget, 40
    rounds = calls[1:]
    assert len(rounds) >= 2 and all(strategy == "bb" for strategy, *_ in rounds)
    assert all(found for *_, found in rounds[:-1])
    assert not rounds[-1][3] and rounds[-1][2] is optimal.Outcome.UNKNOWN
    assert not plan.stats.actions_minimal
    assert sum(limit for _, limit, *_ in rounds) < 2000


def test_branch_and_bound_that_exhausts_a_round_proves_the_fewest_actions(monkeypatch):
    # With the core-guided proof cut short, a round of branch-and-bound finds 21 actions and
    # proves that no plan of 15 steps has 20 or fewer.
    plan, calls = _stack_with_least_budget(monkeypatch, 400)
    assert (plan.makespan, len(plan.actions), plan.stats.actions_minimal) == (15, 21, True)
    assert calls[0][0] == "usc" and calls[0][2] is optimal.Outcome.UNKNOWN
    assert calls[-1][0] == "bb" and calls[-1][2] is optimal.Outcome.SAT


def test_the_same_task_gives_the_same_plan_whatever_the_string_hashing(tmp_path):
    # Python hashes strings differently in every process; the plan must not follow (it did:
    # StackBlock-5 seed 0 came back as three different plans of 12 steps under three seeds).
    plans = set()
    for seed in ("1", "2", "3"):
        out = tmp_path / f"plan-{seed}.json"
        subprocess.run(
            [sys.executable, "-m", "llmmap.cli", "plan", "--task", "stackblock-5", "--seed", "0"]
            + ["--json", str(out)],
            env={**os.environ, "PYTHONHASHSEED": seed},
            capture_output=True,
            timeout=120,
            check=True,
        )
        plans.add(
            ParallelPlan.model_validate_json(out.read_text()).model_dump_json(exclude={"stats"})
        )
    assert len(plans) == 1


def test_a_plan_whose_fewest_actions_are_not_searched_has_no_action_it_can_do_without():
    # StackBlock-4 seed 10 at its 11 steps: the makespan search's plan had 25 actions, of
    # which greedy elimination drops 4 (18 are the proven fewest).
    task = generate("stackblock-4", 10)
    problem = get_writer("builtin").write(task.scene, task.instruction, problem_name(task))
    rule = ParallelRule.from_scene(task.scene, "free")
    plan = OptimalPlanner(fewest_share=0).solve_here(bimanual_domain(), problem, 60, rule=rule)
    _check(problem, plan)
    assert plan.stats.makespan_optimal and not plan.stats.actions_minimal
    grounded = ground(bimanual_domain(), problem)
    steps = steps_of(grounded, [[str(a) for a in step] for step in plan.steps])
    kept = drop_redundant_actions(grounded.init, grounded.goal, steps, rule)
    assert sum(map(len, kept)) == len(plan.actions) == 21


def test_a_probe_plan_that_loses_its_detour_down_to_the_lower_bound_is_proven_minimal(
    monkeypatch,
):
    # A solver that proves no plan below 6 steps, never settles 6 or 7, and gives the 8-step
    # plan with a detour from 8 on: without the detour's two steps the plan meets the bound.
    domain, problem = bimanual_domain(), _problem("detour_three_blocks.pddl")
    padded = steps_of(ground(domain, problem), DETOUR_STEPS)

    class Stuck(_FakeSolver):
        def solve(self, horizon, until, conflicts=None):
            if horizon >= len(padded):
                return optimal.Outcome.SAT, padded
            if horizon < 6:
                return optimal.Outcome.UNSAT, None
            time.sleep(max(0.0, until - time.monotonic()))
            return optimal.Outcome.UNKNOWN, None

    monkeypatch.setattr(optimal, "StepSolver", Stuck)
    plan = OptimalPlanner().solve(domain, problem, timeout=1.0)
    _check(problem, plan)
    assert plan.makespan == 6 and len(plan.actions) == sum(map(len, padded)) - 3
    assert plan.stats.makespan_optimal and plan.stats.makespan_lower_bound == 6
