"""The optimal planner on IPC 2011 barman (costs ignored): how long the minimal makespan takes.

    python benchmarks/barman.py                          # pfile01-001, timeout 60 s
    python benchmarks/barman.py --problems pfile01-001,pfile01-002 --timeout 300

Reads the files from the shared IPC collection unchanged. A parser that refuses action costs
gets a copy with them taken out (the `:functions` block, `increase` effects, `:metric`, the
`:action-costs` requirement and the `(= (total-cost) 0)` initial value), held in memory only:
costs play no part in the makespan. Prints one line per problem and writes JSON; the known
minimal makespan of pfile01-001 is 31 (`../shared/benchmarks/ipc/README.md`).
"""

from __future__ import annotations

import argparse
import json
import re
import resource
import sys
import time
from pathlib import Path

from pydantic import BaseModel

from llmmap.errors import LlmmapError, PddlError
from llmmap.pddl.model import Domain, Problem
from llmmap.pddl.parser import parse_domain, parse_problem
from llmmap.plan.planners import get_planner

# The shared IPC collection beside the project's folder.
DEFAULT_DIR = Path(__file__).resolve().parents[2] / "shared/benchmarks/ipc/barman-opt11-strips"

_COSTS = (
    re.compile(r"\(:functions\s*\(total-cost\)\s*(-\s*number\s*)?\)"),
    re.compile(r"\(increase\s*\(total-cost\)\s*\d+\s*\)"),
    re.compile(r"\(:metric\s+minimize\s*\(total-cost\)\s*\)"),
    re.compile(r"\(=\s*\(total-cost\)\s*0\s*\)"),
    re.compile(r":action-costs"),
)


class Run(BaseModel):
    problem: str
    ok: bool
    error: str | None = None
    costs_stripped: bool
    makespan: int | None = None
    actions: int | None = None
    makespan_optimal: bool = False
    actions_minimal: bool = False
    lower_bound: int | None = None
    planner_s: float | None = None
    cpu_s: float  # this process and its reaped children, over the planner call


def cpu_seconds() -> float:
    """CPU time of this process and of the planner's child processes it has reaped."""
    return sum(
        r.ru_utime + r.ru_stime
        for r in map(resource.getrusage, (resource.RUSAGE_SELF, resource.RUSAGE_CHILDREN))
    )


def without_costs(text: str) -> str:
    for pattern in _COSTS:
        text = pattern.sub("", text)
    return text


def read(domain_file: Path, problem_file: Path) -> tuple[Domain, Problem, bool]:
    """Parse the files as they are, or without their action costs if the parser refuses them."""
    domain_text, problem_text = domain_file.read_text(), problem_file.read_text()
    try:
        return parse_domain(domain_text), parse_problem(problem_text), False
    except PddlError:
        domain_text, problem_text = without_costs(domain_text), without_costs(problem_text)
        return parse_domain(domain_text), parse_problem(problem_text), True


def run(folder: Path, name: str, timeout: float) -> Run:
    domain, problem, stripped = read(folder / "domain.pddl", folder / f"{name}.pddl")
    start = cpu_seconds()
    try:
        plan = get_planner("optimal").solve(domain, problem, timeout)
    except LlmmapError as e:
        return Run(
            problem=name,
            ok=False,
            error=f"{type(e).__name__}: {e}",
            costs_stripped=stripped,
            cpu_s=cpu_seconds() - start,
        )
    return Run(
        problem=name,
        ok=True,
        costs_stripped=stripped,
        makespan=plan.makespan,
        actions=len(plan.actions),
        makespan_optimal=plan.stats.makespan_optimal,
        actions_minimal=plan.stats.actions_minimal,
        lower_bound=plan.stats.makespan_lower_bound,
        planner_s=plan.stats.planner_s,
        cpu_s=cpu_seconds() - start,
    )


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--dir", type=Path, default=DEFAULT_DIR, help="the barman folder")
    parser.add_argument("--problems", default="pfile01-001")
    parser.add_argument("--timeout", type=float, default=60.0)
    parser.add_argument("--out", default="bench-barman.json")
    args = parser.parse_args()
    runs = []
    for name in args.problems.split(","):
        started = time.perf_counter()
        runs.append(run(args.dir, name, args.timeout))
        r = runs[-1]
        proven = "proven minimal" if r.makespan_optimal else f"not proven (>= {r.lower_bound})"
        fewest = " (fewest proven)" if r.actions_minimal else ""
        outcome = f"makespan {r.makespan} {proven}, {r.actions} actions{fewest}"
        if not r.ok:
            outcome = str(r.error)
        print(
            f"{name}: {outcome}; planner {r.planner_s or time.perf_counter() - started:.1f} s, "
            f"CPU {r.cpu_s:.1f} s, timeout {args.timeout:g} s"
            + (", costs stripped" if r.costs_stripped else ""),
            flush=True,
        )
        Path(args.out).write_text(json.dumps([x.model_dump() for x in runs], indent=1))
    return 0


if __name__ == "__main__":
    sys.exit(main())
