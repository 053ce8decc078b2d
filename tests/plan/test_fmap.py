import dataclasses
import multiprocessing
import shutil
import threading
import time
from pathlib import Path

import pytest

from llmmap.domain import bimanual_domain
from llmmap.errors import PlannerMissing, PlannerTimeout, Unsolvable
from llmmap.execute.executor import execute_problem
from llmmap.pddl.model import Atom
from llmmap.pddl.parser import parse_problem
from llmmap.pipeline import plan_task
from llmmap.plan import fmap
from llmmap.plan.planners import get_planner
from llmmap.tasks.registry import generate

from ..conftest import FIXTURES as SHARED_FIXTURES

FIXTURES = Path(__file__).parent / "fixtures"
# FMAP listens on a fixed port, so its runs wait for one another (a machine-wide lock); under
# `pytest -n` they share one worker, so that no test here waits for another worker's FMAP run.
pytestmark = pytest.mark.xdist_group("fmap")


def _problem(name: str):
    return parse_problem((FIXTURES / name).read_text())


def _fmap_installed() -> None:
    if shutil.which("java") is None:
        pytest.skip("java is not installed")
    pytest.importorskip("unified_planning")
    pytest.importorskip("up_fmap")


def _passes(domain, problem, plan) -> bool:
    return execute_problem(domain, problem, plan).success


def _hold_lock(held, release) -> None:
    with fmap.fmap_lock(10):
        held.set()
        release.wait(10)


def test_lock_excludes_another_process_and_is_freed():
    context = multiprocessing.get_context("fork")
    held, release = context.Event(), context.Event()
    holder = context.Process(target=_hold_lock, args=(held, release))
    holder.start()
    try:
        assert held.wait(10)
        with pytest.raises(PlannerTimeout, match="lock"), fmap.fmap_lock(0.3):
            pass
    finally:
        release.set()
        holder.join(10)
    start = time.monotonic()
    with fmap.fmap_lock(5):
        assert time.monotonic() - start < 1


def test_missing_java_is_reported(monkeypatch):
    monkeypatch.setattr(fmap.shutil, "which", lambda name: None)
    with pytest.raises(PlannerMissing, match="Java"):
        fmap.FmapPlanner().solve(bimanual_domain(), _problem("up_toy.pddl"), timeout=10)


@pytest.mark.slow
def test_fmap_plan_passes_the_executor(tmp_path, monkeypatch):
    _fmap_installed()
    monkeypatch.chdir(tmp_path)
    domain, problem = bimanual_domain(), _problem("up_toy.pddl")
    plan = get_planner("fmap").solve(domain, problem, timeout=60)
    assert _passes(domain, problem, plan)
    assert plan.stats.planner == "fmap"
    assert plan.stats.sequential_length == len(plan.actions)
    assert any(len(step) == 2 for step in plan.steps)  # both hands at once
    assert list(tmp_path.iterdir()) == []


@pytest.mark.slow
def test_fmap_own_steps_and_deordered_plan_agree():
    _fmap_installed()
    domain, problem = bimanual_domain(), _problem("up_toy.pddl")
    own, deordered = fmap.FmapPlanner().solve_both(domain, problem, timeout=60)
    assert own is not None and _passes(domain, problem, own)
    assert _passes(domain, problem, deordered)
    assert sorted(map(str, own.actions)) == sorted(map(str, deordered.actions))
    # Earliest-step scheduling can only shorten FMAP's valid time steps.
    assert deordered.makespan <= own.makespan


@pytest.mark.slow
def test_two_runs_at_once_both_finish():
    _fmap_installed()
    domain, problem = bimanual_domain(), _problem("up_toy.pddl")
    results: list[object] = []

    def run() -> None:
        try:
            results.append(fmap.FmapPlanner().solve(domain, problem, timeout=60))
        except Exception as e:  # collected, so the assertion below shows it
            results.append(e)

    threads = [threading.Thread(target=run) for _ in range(2)]
    for t in threads:
        t.start()
    for t in threads:
        t.join(timeout=180)
    assert len(results) == 2
    assert not [r for r in results if isinstance(r, Exception)], results
    assert all(_passes(domain, problem, r) for r in results)


@pytest.mark.slow
def test_timeout_kills_java_and_frees_the_port(own_processes):
    _fmap_installed()
    domain = bimanual_domain()
    with pytest.raises(PlannerTimeout, match="fmap"):
        fmap.FmapPlanner().solve(domain, _problem("up_stack8.pddl"), timeout=3)
    assert own_processes("FMAP.jar", "llmmap-fmap-") == []
    toy = _problem("up_toy.pddl")
    assert _passes(domain, toy, fmap.FmapPlanner().solve(domain, toy, timeout=60))


@pytest.mark.slow
@pytest.mark.parametrize(
    "goal",
    [(Atom("on", ("b1", "b2")), Atom("on", ("b2", "b1"))), (Atom("has_water", ("b1",)),)],
    ids=["search-fails", "unreachable"],
)
def test_unsolvable_problem_is_reported(goal):
    _fmap_installed()
    problem = dataclasses.replace(_problem("up_toy.pddl"), goal=goal)
    with pytest.raises(Unsolvable):
        fmap.FmapPlanner().solve(bimanual_domain(), problem, timeout=60)


@pytest.mark.slow
@pytest.mark.parametrize("seed", [0, 1])
def test_under_safe_fmap_plans_keep_the_arms_apart(seed):
    """ServeWater seed 1: the free optimum crosses the arms at the handover point."""
    _fmap_installed()
    task = generate("servewater", seed)
    run = plan_task(task, planner="fmap", timeout=60, parallel="safe")
    assert run.report.success, run.report.failure
    assert run.plan.stats.parallel == "safe"


@pytest.mark.slow
@pytest.mark.parametrize(
    ("path", "hands"),
    [
        (FIXTURES / "three_hands_relay.pddl", ("left", "middle", "right")),
        (SHARED_FIXTURES / "three_hands_bowl.pddl", ("left", "middle", "right")),
        (FIXTURES / "four_hands_chain.pddl", ("left1", "right1", "left2", "right2")),
    ],
    ids=["three-relay", "three-bowl", "four-chain"],
)
def test_fmap_plans_with_one_agent_per_hand_for_three_and_four_hands(path, hands):
    _fmap_installed()
    from llmmap.plan.multiagent import build_ma_problem

    domain, problem = bimanual_domain(), parse_problem(path.read_text())
    assert tuple(a.name for a in build_ma_problem(domain, problem).agents) == hands
    plan = get_planner("fmap").solve(domain, problem, timeout=120)
    assert _passes(domain, problem, plan)
    used = {h for a in plan.actions for h in a.hands}
    joint = [a for a in plan.actions if a.action == "co_hold"]
    if "b1" in problem.objects:  # the block passes through every hand, end to end
        assert used == set(hands)
    if "bowl" in problem.objects:  # lifted by the two hands the goal names
        assert [a.hands for a in joint][-1:] == [tuple(a.args[1] for a in problem.goal[-2:])]
