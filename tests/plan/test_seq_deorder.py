import dataclasses
from pathlib import Path

import pytest

from llmmap.domain import bimanual_domain
from llmmap.errors import PlannerMissing, PlannerTimeout, Unsolvable
from llmmap.execute.executor import execute_problem
from llmmap.execute.ground_truth import validate
from llmmap.pddl.model import Atom
from llmmap.pddl.parser import parse_problem
from llmmap.pipeline import plan_task
from llmmap.plan.planners import get_planner
from llmmap.plan.seq_deorder import BfwsDeorderPlanner, SeqDeorderPlanner
from llmmap.plan.unified import require
from llmmap.tasks.registry import generate

FIXTURES = Path(__file__).parent / "fixtures"
# Each block on the other: reachable ignoring deletes, impossible with them.
CYCLE = (Atom("on", ("b1", "b2")), Atom("on", ("b2", "b1")))


def _problem(name: str):
    return parse_problem((FIXTURES / name).read_text())


def _planners_installed() -> None:
    pytest.importorskip("unified_planning")
    pytest.importorskip("up_fast_downward")


def test_a_missing_package_says_how_to_install_it():
    with pytest.raises(PlannerMissing, match=r"pip install 'llmmap\[planners\]'"):
        require("llmmap_no_such_package", "seq-deorder")


@pytest.mark.slow
@pytest.mark.parametrize("name", ["up_toy.pddl", "up_stack4.pddl", "up_stack5.pddl"])
def test_plans_pass_the_executor(name, tmp_path, monkeypatch):
    _planners_installed()
    monkeypatch.chdir(tmp_path)
    domain, problem = bimanual_domain(), _problem(name)
    plan = get_planner("seq-deorder").solve(domain, problem, timeout=60)
    report = execute_problem(domain, problem, plan)
    assert report.success, report.failure
    assert plan.stats.planner == "seq-deorder"
    assert plan.stats.planner_s > 0
    assert plan.stats.sequential_length == len(plan.actions)
    assert plan.makespan < len(plan.actions)  # the two hands work at once somewhere
    assert list(tmp_path.iterdir()) == []  # Fast Downward's files stayed in the child's dir


@pytest.mark.slow
def test_lama_alias_is_accepted():
    _planners_installed()
    domain, problem = bimanual_domain(), _problem("up_toy.pddl")
    plan = SeqDeorderPlanner("lama-first").solve(domain, problem, timeout=60)
    assert execute_problem(domain, problem, plan).success


@pytest.mark.slow
def test_timeout_kills_fast_downward_too(own_processes):
    # UP starts Fast Downward in a session of its own; the deadline must still reach it.
    _planners_installed()
    domain, problem = bimanual_domain(), _problem("up_stack8.pddl")
    with pytest.raises(PlannerTimeout, match="seq-deorder"):
        SeqDeorderPlanner("astar(blind())").solve(domain, problem, timeout=2)
    assert own_processes("llmmap-seq-deorder-") == []


@pytest.mark.slow
def test_unsolvable_problem_is_reported():
    _planners_installed()
    problem = dataclasses.replace(_problem("up_toy.pddl"), goal=CYCLE)
    with pytest.raises(Unsolvable):
        SeqDeorderPlanner().solve(bimanual_domain(), problem, timeout=60)


@pytest.mark.slow
@pytest.mark.parametrize("name", ["up_toy.pddl", "up_stack5.pddl"])
def test_bfws_plans_pass_the_executor(name, tmp_path, monkeypatch):
    pytest.importorskip("lapkt")
    pytest.importorskip("clingo")
    monkeypatch.chdir(tmp_path)
    domain, problem = bimanual_domain(), _problem(name)
    plan = BfwsDeorderPlanner().solve(domain, problem, timeout=60)
    assert execute_problem(domain, problem, plan).success
    assert plan.stats.planner == "seq-deorder-bfws"
    assert list(tmp_path.iterdir()) == []


@pytest.mark.slow
@pytest.mark.parametrize(
    "goal", [CYCLE, (Atom("has_water", ("b1",)),)], ids=["search-fails", "unreachable"]
)
def test_bfws_unsolvable_problem_is_reported(goal):
    pytest.importorskip("lapkt")
    pytest.importorskip("clingo")
    problem = dataclasses.replace(_problem("up_toy.pddl"), goal=goal)
    with pytest.raises(Unsolvable):
        BfwsDeorderPlanner().solve(bimanual_domain(), problem, timeout=60)


@pytest.mark.slow
@pytest.mark.parametrize("planner", ["seq-deorder", "seq-deorder-bfws"])
@pytest.mark.parametrize(("family", "seed"), [("stackblock-4", 0), ("stackblock-5", 0)])
def test_under_safe_the_deordered_plan_keeps_the_arms_apart(planner, family, seed):
    """Both instances have free plans that cross the arms (benchmarks/parallel.py)."""
    if planner == "seq-deorder":
        _planners_installed()
    else:
        pytest.importorskip("lapkt")
    task = generate(family, seed)
    run = plan_task(task, planner=planner, timeout=60, parallel="safe")
    assert run.report.success, run.report.failure
    assert run.plan.stats.parallel == "safe"
    assert validate(task, run.plan, "safe").success


@pytest.mark.slow
@pytest.mark.parametrize("planner", [SeqDeorderPlanner, BfwsDeorderPlanner])
@pytest.mark.parametrize(
    ("name", "makespan"), [("three_hands_relay.pddl", 12), ("four_hands_chain.pddl", 12)]
)
def test_deordering_runs_three_and_four_hands_in_parallel(
    planner, name, makespan, tmp_path, monkeypatch
):
    _planners_installed()
    if planner is BfwsDeorderPlanner:
        pytest.importorskip("lapkt")
        monkeypatch.chdir(tmp_path)  # as in the test above: BFWS writes its files where it runs
    domain, problem = bimanual_domain(), _problem(name)
    plan = planner().solve(domain, problem, timeout=60)
    assert execute_problem(domain, problem, plan).success
    # The hands pass the block along, each one after the other, in far fewer steps than the
    # sequential plan has actions; the four-hand chain lifts the bowl meanwhile.
    assert plan.makespan >= makespan and plan.makespan < len(plan.actions)
