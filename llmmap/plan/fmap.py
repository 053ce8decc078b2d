"""FMAP, the multi-agent forward partial-order planner, on the multi-agent view of the problem.

FMAP (Java, through up-fmap) listens on the fixed TCP port 38000, so only one run may exist
on the machine at a time: every run holds an exclusive file lock under the system temp dir.
Waiting for the lock is not planning time; it is bounded by the same limit as the run.

FMAP prints each action with a time step; every action of step t comes before every action
of step t+1.  The plan keeps those steps when they pass the executor's rules, so FMAP is
judged on its own parallel solution; otherwise the same actions, in time order, are
deordered and rescheduled (`plan_from_sequence`).  Under the safe step rule FMAP's steps
must also keep the arms apart (it plans without the rule), and the rescheduling keeps them
apart.  `FmapPlanner.solve_both` returns both.
"""

from __future__ import annotations

import errno
import fcntl
import os
import re
import shutil
import tempfile
import threading
import time
from collections.abc import Iterator
from contextlib import contextmanager
from typing import Any

from llmmap.errors import PlannerCrashed, PlannerMissing, PlannerTimeout, Unsolvable
from llmmap.pddl.grounding import GroundAction
from llmmap.pddl.model import Domain, Problem
from llmmap.plan.deadline import run_with_deadline
from llmmap.plan.model import ParallelPlan, PlanStats
from llmmap.plan.multiagent import build_ma_problem, to_ground_action
from llmmap.plan.parallel import FREE, ParallelRule
from llmmap.plan.partial_order import first_fault, plan_from_sequence, plan_from_steps
from llmmap.plan.unified import require, solved_plan, up_environment

LOCK_PATH = os.path.join(tempfile.gettempdir(), "llmmap-fmap-port-38000.lock")
_LOCK_POLL_S = 0.05
_THREAD_LOCK = threading.Lock()
# What FMAP prints when it fails: the wrapper then reports "no plan", not an error.
_FMAP_ERROR = re.compile(r"[Ee]rror|[Ee]xception|not available")


class FmapPlanner:
    """FMAP on the multi-agent view, one agent per hand; its own time steps kept when valid."""

    name = "fmap"

    def __init__(self, heuristic: int | None = None) -> None:
        """`heuristic` is FMAP's -h: 1 DTG, 2 DTG + landmarks (FMAP's default), 3 incremental
        DTG + landmarks; 0 (FF) is refused by FMAP on multi-agent tasks."""
        self.heuristic = heuristic

    def solve(
        self, domain: Domain, problem: Problem, timeout: float, rule: ParallelRule = FREE
    ) -> ParallelPlan:
        own, deordered = self.solve_both(domain, problem, timeout, rule)
        return own if own is not None else deordered

    def solve_both(
        self, domain: Domain, problem: Problem, timeout: float, rule: ParallelRule = FREE
    ) -> tuple[ParallelPlan | None, ParallelPlan]:
        """Return FMAP's own steps (None when they break an executor rule) and the deordered
        plan of the same actions."""
        if shutil.which("java") is None:
            raise PlannerMissing(
                "planner 'fmap' needs Java: install a Java runtime (11 or later) so that "
                "`java` is on the PATH, e.g. apt-get install default-jre-headless"
            )
        up_environment(self.name)
        require("up_fmap", self.name)
        with fmap_lock(timeout):
            start = time.perf_counter()
            steps = run_with_deadline(
                fmap_steps, domain, problem, self.heuristic, timeout=timeout, label=self.name
            )
            planner_s = time.perf_counter() - start
        actions = [a for step in steps for a in step]
        stats = PlanStats(
            planner=self.name,
            planner_s=planner_s,
            sequential_length=len(actions),
            parallel=rule.mode,
        )
        fault = first_fault(problem.init, problem.goal, [[a] for a in actions])
        if fault is not None:
            # FMAP can end "solved" with a plan that is not one, e.g. empty after an error.
            raise PlannerCrashed(f"fmap returned an invalid plan: {fault}")
        deordered = plan_from_sequence(actions, stats, rule, problem.init)
        valid = first_fault(problem.init, problem.goal, steps, rule) is None
        return (plan_from_steps(steps, stats) if valid else None), deordered


@contextmanager
def fmap_lock(timeout: float) -> Iterator[None]:
    """Hold the machine-wide FMAP lock, waiting at most `timeout` seconds for it.

    A POSIX record lock (lockf) across processes, because a forked child does not inherit it
    (a flock would stay held by any planner child another thread forks meanwhile); record
    locks do not exclude threads of one process, so a thread lock comes first."""
    deadline = time.monotonic() + timeout
    busy = PlannerTimeout(
        f"fmap: another FMAP run held the port-38000 lock ({LOCK_PATH}) "
        f"for the whole {timeout:g} s limit"
    )
    if not _THREAD_LOCK.acquire(timeout=max(timeout, 0.0)):
        raise busy
    try:
        fd = os.open(LOCK_PATH, os.O_RDWR | os.O_CREAT | os.O_CLOEXEC, 0o666)
        try:
            while True:
                try:
                    fcntl.lockf(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
                    break
                except OSError as e:
                    if e.errno not in (errno.EACCES, errno.EAGAIN):
                        raise
                    if time.monotonic() >= deadline:
                        raise busy from None
                    time.sleep(_LOCK_POLL_S)
            yield
        finally:
            os.close(fd)  # releases the record lock
    finally:
        _THREAD_LOCK.release()


def fmap_steps(
    domain: Domain, problem: Problem, heuristic: int | None = None
) -> list[list[GroundAction]]:
    """Run FMAP on the multi-agent view; return its plan as our actions, step by step
    (runs in the child)."""
    import up_fmap  # noqa: F401 - registers the "fmap" engine
    from unified_planning.shortcuts import OneshotPlanner

    params = {} if heuristic is None else {"heuristic": str(heuristic)}
    with OneshotPlanner(name="fmap", params=params) as engine:
        result = engine.solve(build_ma_problem(domain, problem))
    if result.plan is None or not result.plan.get_adjacency_list:
        errors = [
            line.strip()
            for m in result.log_messages or ()
            for line in m.message.splitlines()
            if _FMAP_ERROR.search(line)
        ]
        # FMAP says "unsolvable" only through these exceptions.
        if any("Goal not achieved" in e for e in errors):
            raise Unsolvable("fmap: the goal is unreachable (FMAP's grounding cannot reach it)")
        if any('"solution" is null' in e for e in errors):
            raise Unsolvable("fmap: FMAP ended its search without a plan")
        if any("Address already in use" in e for e in errors):
            raise PlannerCrashed(
                "fmap failed: TCP port 38000 is taken by another program (a leftover FMAP "
                "Java process started outside llmmap?)"
            )
        if errors:
            raise PlannerCrashed("fmap failed: " + " | ".join(errors[:3]))
    plan = solved_plan(result, "fmap")
    return [
        [
            to_ground_action(domain, problem, ai.action.name, ai.agent.name, _names(ai))
            for ai in step
        ]
        for step in time_steps(plan)
    ]


def _names(instance: Any) -> list[str]:
    return [p.object().name for p in instance.actual_parameters]


def time_steps(plan: Any) -> list[list[Any]]:
    """Recover FMAP's time steps from up-fmap's partial-order plan.

    up-fmap links every action of a step to every action of the next, so an action's step is
    the length of the longest chain of predecessors before it."""
    successors = plan.get_adjacency_list
    nodes = list(dict.fromkeys([*successors, *(s for ss in successors.values() for s in ss)]))
    depth = {n: 0 for n in nodes}
    for node in _topological(nodes, successors):
        for nxt in successors.get(node, ()):
            depth[nxt] = max(depth[nxt], depth[node] + 1)
    steps: list[list[Any]] = [[] for _ in range(max(depth.values(), default=-1) + 1)]
    for node in nodes:
        steps[depth[node]].append(node)
    return steps


def _topological(nodes: list[Any], successors: dict[Any, list[Any]]) -> list[Any]:
    indegree = {n: 0 for n in nodes}
    for ss in successors.values():
        for s in ss:
            indegree[s] += 1
    order = [n for n in nodes if indegree[n] == 0]
    for node in order:  # the list grows while it is read
        for s in successors.get(node, ()):
            indegree[s] -= 1
            if indegree[s] == 0:
                order.append(s)
    if len(order) != len(nodes):
        raise PlannerCrashed("fmap returned a plan whose order has a cycle")
    return order
