"""The paper's fallback planner: one sequential plan for both hands, then deorder and schedule.

A classical planner solves the single-agent problem, where the hand is an action parameter;
`plan_from_sequence` keeps only the orderings that the actions' effects force and gives
every action its earliest step.  Two sources of the sequence:

* `SeqDeorderPlanner`: Fast Downward through up-fast-downward (installed with the planners);
* `BfwsDeorderPlanner`: BFWS from LAPKT (PyPI `lapkt`, which grounds with `clingo`), the
  planner the paper names for this fallback.  It runs LAPKT's own command line, without
  unified-planning.
"""

from __future__ import annotations

import subprocess
import sys
import time
from collections.abc import Callable
from pathlib import Path

from llmmap.errors import PddlError, PlannerCrashed, Unsolvable
from llmmap.pddl.grounding import GroundAction, instantiate
from llmmap.pddl.model import Domain, Problem
from llmmap.pddl.parser import read_sexpr
from llmmap.pddl.writer import problem_to_pddl
from llmmap.plan.deadline import run_with_deadline
from llmmap.plan.model import ParallelPlan, PlanStats
from llmmap.plan.parallel import FREE, ParallelRule
from llmmap.plan.partial_order import plan_from_sequence
from llmmap.plan.unified import (
    domain_to_pddl,
    require,
    solved_plan,
    to_ground_actions,
    to_up_problem,
    up_environment,
)

# Measured on this domain's 4-8 block stacking problems (one or two piles): lama-first gave
# a makespan after deordering no longer than lazy_wastar([ff()],w=3) on 8 of 10, in about
# the same time (0.4-1.0 s), while wastar needed 23 s on 8 blocks in one pile.
DEFAULT_SEARCH = "lama-first"
DEFAULT_BFWS = "DUAL-BFWS"

# Runs in the child: a module-level function, so that it could also be pickled.
PlanFunction = Callable[[Domain, Problem, str], list[GroundAction]]


class SeqDeorderPlanner:
    """Fast Downward sequential plan, deordered into a two-hand parallel plan."""

    name = "seq-deorder"

    def __init__(self, search: str = DEFAULT_SEARCH) -> None:
        """`search` is a Fast Downward search configuration or an alias like "lama-first"."""
        self.search = search

    def solve(
        self, domain: Domain, problem: Problem, timeout: float, rule: ParallelRule = FREE
    ) -> ParallelPlan:
        """Plan the sequence in a child under the deadline; deorder and schedule it here, the
        arms kept apart under a safe rule."""
        self._prepare()
        start = time.perf_counter()
        actions = run_with_deadline(
            self._plan_function(), domain, problem, self.search, timeout=timeout, label=self.name
        )
        stats = PlanStats(
            planner=self.name,
            planner_s=time.perf_counter() - start,
            sequential_length=len(actions),
            parallel=rule.mode,
        )
        return plan_from_sequence(actions, stats, rule, problem.init)

    def _prepare(self) -> None:
        # Import in the parent: the forked child then inherits it instead of paying for it.
        up_environment(self.name)
        require("up_fast_downward", self.name)

    def _plan_function(self) -> PlanFunction:
        return fast_downward_plan


class BfwsDeorderPlanner(SeqDeorderPlanner):
    """LAPKT's BFWS sequential plan, deordered into a two-hand parallel plan."""

    name = "seq-deorder-bfws"

    def __init__(self, search: str = DEFAULT_BFWS) -> None:
        """`search` is a BFWS variant of LAPKT's --search_type, e.g. "DUAL-BFWS"."""
        self.search = search

    def _prepare(self) -> None:
        require("lapkt", self.name)
        require("clingo", self.name)

    def _plan_function(self) -> PlanFunction:
        return bfws_plan


def fast_downward_plan(domain: Domain, problem: Problem, search: str) -> list[GroundAction]:
    """Return Fast Downward's sequential plan as our ground actions (runs in the child)."""
    from unified_planning.shortcuts import OneshotPlanner

    up_problem = to_up_problem(domain, problem, "seq-deorder")
    # A bare name such as "lama-first" is one of Fast Downward's aliases.
    key = "fast_downward_search_config" if "(" in search else "fast_downward_alias"
    params = {key: search.replace(" ", "")}
    with OneshotPlanner(name="fast-downward", params=params) as engine:
        result = engine.solve(up_problem)
    return to_ground_actions(domain, problem, solved_plan(result, "seq-deorder"))


# lapkt_cmd.py, the tool LAPKT installs, is a script in the environment's bin directory,
# which need not be on PATH; its three lines run here through the same interpreter.
_LAPKT_MAIN = (
    "from lapkt.parseargs import process_arguments\n"
    "from lapkt.load_planner import Planner\n"
    "print('PLANNER_EXIT_CODE:', Planner(process_arguments()).solve())\n"
)


def bfws_plan(domain: Domain, problem: Problem, search: str) -> list[GroundAction]:
    """Return LAPKT BFWS's sequential plan as our ground actions (runs in the child, whose
    working directory is a fresh temp dir)."""
    Path("domain.pddl").write_text(domain_to_pddl(domain))
    Path("problem.pddl").write_text(problem_to_pddl(problem))
    command = [
        sys.executable,
        "-c",
        _LAPKT_MAIN,
        "BFWS",
        "-d",
        "domain.pddl",
        "-p",
        "problem.pddl",
        "--plan_file",
        "plan.ipc",
        "--search_type",
        search,
    ]
    run = subprocess.run(command, capture_output=True, text=True, check=False)
    plan_file = Path("plan.ipc")
    if "Plan found with cost: NOTFOUND" in run.stdout:  # LAPKT still says SUCCESS
        raise Unsolvable(f"seq-deorder-bfws: {search} ended its search without a plan")
    if run.returncode != 0 or "PLANNER_EXIT_CODE: SUCCESS" not in run.stdout:
        output = run.stdout + run.stderr
        if "ReachabilityLPUnsolvable" in output:  # tarski's grounder: not even relaxed
            raise Unsolvable("seq-deorder-bfws: the goal is unreachable, even ignoring deletes")
        tail = "\n  ".join(output.strip().splitlines()[-6:])
        raise PlannerCrashed(f"seq-deorder-bfws: LAPKT failed (exit {run.returncode}):\n  {tail}")
    objects = problem.all_objects(domain)
    out = []
    for line in plan_file.read_text().splitlines():
        if not line.strip() or line.lstrip().startswith(";"):
            continue
        try:
            name, *args = (s.text for s in read_sexpr(line, "plan").items)
            schema = domain.actions.get(name)
            if schema is None:
                raise PddlError(f"unknown action {name!r}")
            out.append(instantiate(domain, objects, schema, tuple(args)))
        except (PddlError, AttributeError) as e:
            raise PlannerCrashed(f"seq-deorder-bfws: a plan line does not fit: {line}: {e}") from e
    return out
