"""`llmmap.solve` and `llmmap.check` on plain PDDL, and the IPC plan format."""

import subprocess
import sys

import pytest

import llmmap
from llmmap.errors import InputError, PddlError, PlannerMissing
from llmmap.plan.planners import planner_names
from llmmap.solving import load, read_ipc_plan, to_ipc

from .conftest import IPC_DIR, needs_ipc

ELEVATORS = IPC_DIR / "elevators-opt08-strips"


def _texts(folder: str, instance: str) -> tuple[str, str]:
    return (
        (IPC_DIR / folder / "domain.pddl").read_text(),
        (IPC_DIR / folder / f"{instance}.pddl").read_text(),
    )


def test_import_llmmap_loads_no_planner():
    code = "import sys, llmmap; print('clingo' in sys.modules, 'llmmap.solving' in sys.modules)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.split() == ["False", "False"]


@needs_ipc
def test_solve_returns_a_checked_plan_with_the_agents_and_its_cost():
    domain_text, problem_text = _texts("elevators-opt08-strips", "p02")
    plan = llmmap.solve(domain_text, problem_text, agent_type="elevator")
    assert plan.makespan == 3 and plan.stats.makespan_optimal
    assert set(plan.hands) == {"fast0", "fast1", "slow0-0", "slow1-0"}
    assert plan.stats.cost is not None and plan.stats.cost_minimal
    # each elevator does at most one action per step
    for step in plan.steps:
        used = [h for a in step for h in a.hands]
        assert len(used) == len(set(used))
    # the plan's hands tell `check` the agents' type: elevator, above fast- and slow-elevator
    assert llmmap.check(domain_text, problem_text, plan).success


@needs_ipc
def test_an_ipc_plan_round_trips_and_checks():
    domain_text, problem_text = _texts("gripper", "prob01")
    plan = llmmap.solve(domain_text, problem_text)
    text = to_ipc(plan)
    assert text.splitlines()[-1] == f"; cost = {len(plan.actions)} (unit cost)"
    domain, problem = load(domain_text, problem_text)
    again = read_ipc_plan(text, domain, problem)
    assert [str(a) for a in again.actions] == [str(a) for a in plan.actions]
    assert again.makespan == len(plan.actions)  # one action per step
    assert llmmap.check(domain_text, problem_text, again).success


@needs_ipc
def test_an_invalid_ipc_plan_names_the_first_failing_step_and_rule():
    domain_text, problem_text = _texts("blocks", "probBLOCKS-4-0")
    domain, problem = load(domain_text, problem_text)
    plan = read_ipc_plan("(pick-up b)\n(pick-up c)\n", domain, problem)
    report = llmmap.check(domain_text, problem_text, plan)
    assert not report.success
    assert (report.failure.step, report.failure.rule) == (1, "precondition")
    assert "(handempty)" in str(report.failure)


@needs_ipc
def test_a_timed_ipc_plan_line_is_read_too():
    domain, problem = load(*_texts("blocks", "probBLOCKS-4-0"))
    plan = read_ipc_plan("0.000: (PICK-UP B) [1.000]\n; a comment\n", domain, problem)
    assert [str(a) for a in plan.actions] == ["(pick-up b)"]


@needs_ipc
def test_bad_input_is_refused_with_the_reason():
    domain_text, problem_text = _texts("gripper", "prob01")
    with pytest.raises(InputError, match="--agent-type 'robot' is no type"):
        load(domain_text, problem_text, agent_type="robot")
    with pytest.raises(PddlError, match="undeclared predicate 'rooom'"):
        load(domain_text, problem_text.replace("(room rooma)", "(rooom rooma)"))
    with pytest.raises(InputError, match="fmap' needs agents"):
        llmmap.solve(domain_text, problem_text, planner="fmap")


@pytest.mark.slow
@needs_ipc
@pytest.mark.parametrize("planner", planner_names())
def test_every_planner_solves_an_ipc_instance_through_solve(planner):
    domain_text, problem_text = _texts("elevators-opt08-strips", "p02")
    try:
        plan = llmmap.solve(domain_text, problem_text, planner, 120, agent_type="elevator")
    except PlannerMissing as e:
        pytest.skip(str(e))
    assert plan.stats.planner == planner and plan.makespan >= 3
    assert llmmap.check(domain_text, problem_text, plan, agent_type="elevator").success


@pytest.mark.slow
@needs_ipc
@pytest.mark.parametrize(
    ("planner", "folder", "instance"),
    [
        ("seq-deorder", "gripper", "prob01"),  # untyped
        ("seq-deorder", "storage", "p01"),  # `either` in a predicate
        ("seq-deorder", "logistics00", "probLOGISTICS-4-0"),  # (in ?obj ?obj)
        ("seq-deorder-bfws", "blocks", "probBLOCKS-4-0"),
    ],
)
def test_the_outside_planners_read_untyped_and_either_domains(planner, folder, instance):
    domain_text, problem_text = _texts(folder, instance)
    try:
        plan = llmmap.solve(domain_text, problem_text, planner, 120)
    except PlannerMissing as e:
        pytest.skip(str(e))
    assert llmmap.check(domain_text, problem_text, plan).success
