"""The optimal planner against the minimal makespans the IPC benchmarks' README gives, which
were computed independently (action costs ignored)."""

import dataclasses

import pytest

from llmmap.execute.executor import execute_problem
from llmmap.solving import load

from ..conftest import IPC_DIR as IPC
from ..conftest import needs_ipc

pytestmark = needs_ipc

# All of them take under 1.1 s each, so none is marked slow.
KNOWN = [
    ("blocks", "probBLOCKS-4-0", 6),
    ("gripper", "prob01", 7),
    ("logistics00", "probLOGISTICS-4-0", 9),
    ("satellite", "p01-pfile1", 8),
    ("miconic", "s1-0", 4),
    ("miconic", "s2-0", 6),
    ("elevators-opt08-strips", "p02", 3),
    ("blocks", "probBLOCKS-4-1", 10),
    ("blocks", "probBLOCKS-4-2", 6),
    ("blocks", "probBLOCKS-5-0", 12),
    ("blocks", "probBLOCKS-5-1", 10),
    ("gripper", "prob02", 11),
    ("gripper", "prob03", 15),
    ("logistics00", "probLOGISTICS-4-1", 9),
    ("logistics00", "probLOGISTICS-4-2", 9),
    ("logistics00", "probLOGISTICS-5-0", 9),
    ("logistics00", "probLOGISTICS-5-1", 9),
    ("satellite", "p02-pfile2", 12),
    ("satellite", "p03-pfile3", 6),
    ("miconic", "s3-0", 8),
    ("miconic", "s4-0", 12),
    ("elevators-opt08-strips", "p01", 7),
]


def _plan_and_check(folder: str, instance: str, makespan: int) -> None:
    from llmmap.plan.optimal import OptimalPlanner

    domain, problem = load(
        (IPC / folder / "domain.pddl").read_text(), (IPC / folder / f"{instance}.pddl").read_text()
    )
    problem = dataclasses.replace(problem, minimize_cost=False)
    plan = OptimalPlanner().solve(domain, problem, 120)
    assert (plan.makespan, plan.stats.makespan_optimal) == (makespan, True)
    report = execute_problem(domain, problem, plan)
    assert report.success, report.failure


@pytest.mark.parametrize(("folder", "instance", "makespan"), KNOWN)
def test_the_known_minimal_makespan_is_found_and_proven(folder, instance, makespan):
    _plan_and_check(folder, instance, makespan)
