"""IPC benchmark: llmmap's optimal planner against Fast Downward on classic IPC instances.

    python benchmarks/ipc.py                                  # the default instances below
    python benchmarks/ipc.py --instances blocks/probBLOCKS-4-0,gripper/prob01 --timeout 30

For each instance, in one run and one after the other: llmmap's optimal planner (parallel
steps, agents of type `hand`), Fast Downward's lama-first (`fast-downward` engine of
up-fast-downward) and seq-opt-lmcut (`fast-downward-opt`), each in a child process killed at
the time limit.  Action costs are ignored unless --costs is given (the makespans the IPC
folder's README gives ignore them too); with it, llmmap minimises cost at the minimal
makespan.  FD always reads the problem without costs: its lengths are numbers of actions.
Every plan is checked: llmmap's under the parallel rules, FD's as a sequence.  Prints a
Markdown table and writes every measurement as JSON (after each one).

`s` columns are wall-clock seconds around the child process (for FD without the one-time
unified-planning import); `cpu s` is the child processes' CPU time, which a busy machine
disturbs less.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import os
import platform
import resource
import sys
import time
from collections.abc import Callable
from pathlib import Path

from pydantic import BaseModel

from llmmap.errors import LlmmapError
from llmmap.execute.executor import execute_problem
from llmmap.pddl.model import Domain, Problem
from llmmap.plan.deadline import run_with_deadline
from llmmap.plan.partial_order import first_fault
from llmmap.solving import load

DEFAULT_DIR = Path(__file__).resolve().parents[1].parent / "shared" / "benchmarks" / "ipc"

# The minimal parallel makespans the IPC folder's README gives (computed independently,
# action costs ignored); the default instances are these, plus a few storage problems.
KNOWN_MAKESPAN = {
    "blocks/probBLOCKS-4-0": 6,
    "blocks/probBLOCKS-4-1": 10,
    "blocks/probBLOCKS-4-2": 6,
    "blocks/probBLOCKS-5-0": 12,
    "blocks/probBLOCKS-5-1": 10,
    "gripper/prob01": 7,
    "gripper/prob02": 11,
    "gripper/prob03": 15,
    "logistics00/probLOGISTICS-4-0": 9,
    "logistics00/probLOGISTICS-4-1": 9,
    "logistics00/probLOGISTICS-4-2": 9,
    "logistics00/probLOGISTICS-5-0": 9,
    "logistics00/probLOGISTICS-5-1": 9,
    "satellite/p01-pfile1": 8,
    "satellite/p02-pfile2": 12,
    "satellite/p03-pfile3": 6,
    "miconic/s1-0": 4,
    "miconic/s2-0": 6,
    "miconic/s3-0": 8,
    "miconic/s4-0": 12,
    "elevators-opt08-strips/p01": 7,
    "elevators-opt08-strips/p02": 3,
    "barman-opt11-strips/pfile01-001": 31,
}
DEFAULT_INSTANCES = (*KNOWN_MAKESPAN, "storage/p01", "storage/p02", "storage/p03")
PLANNERS = ("llmmap", "fd-lama", "fd-opt")
_FD_ENGINES = {"fd-lama": "fast-downward", "fd-opt": "fast-downward-opt"}


class Measurement(BaseModel):
    instance: str
    planner: str
    ok: bool
    error: str | None = None
    wall_s: float
    cpu_s: float
    makespan: int | None = None  # llmmap: parallel steps
    proven: bool = False  # llmmap: makespan proven minimal; fd-opt: length proven minimal
    length: int | None = None  # actions
    known_makespan: int | None = None


def _children_cpu() -> float:
    usage = resource.getrusage(resource.RUSAGE_CHILDREN)
    return usage.ru_utime + usage.ru_stime


def _timed(fn: Callable, *args, timeout: float, label: str) -> tuple[object, float, float]:
    """Run fn(*args) in a child process; return its value, wall and CPU seconds."""
    wall, cpu = time.perf_counter(), _children_cpu()
    try:
        value: object = run_with_deadline(fn, *args, timeout=timeout, label=label)
    except LlmmapError as e:
        value = e
    return value, time.perf_counter() - wall, _children_cpu() - cpu


def llmmap_plan(domain: Domain, problem: Problem, timeout: float):
    """llmmap's optimal planner in this (child) process."""
    from llmmap.plan.optimal import HARD_MARGIN_S, SOFT_SHARE, OptimalPlanner

    soft = timeout - min(HARD_MARGIN_S, SOFT_SHARE * timeout)
    return OptimalPlanner().solve_here(domain, problem, soft, timeout)


def fd_plan(domain: Domain, problem: Problem, engine: str) -> tuple[list, bool]:
    """Fast Downward's sequential plan as ground actions, and whether it is proven optimal."""
    from unified_planning.engines import PlanGenerationResultStatus as Status
    from unified_planning.shortcuts import OneshotPlanner

    from llmmap.plan.unified import solved_plan, to_ground_actions, to_up_problem

    with OneshotPlanner(name=engine) as planner:
        result = planner.solve(to_up_problem(domain, problem, engine))
    actions = to_ground_actions(domain, problem, solved_plan(result, engine))
    return actions, result.status == Status.SOLVED_OPTIMALLY


def measure(
    name: str, planner: str, domain: Domain, problem: Problem, timeout: float
) -> Measurement:
    base = {"instance": name, "planner": planner, "known_makespan": KNOWN_MAKESPAN.get(name)}
    if planner == "llmmap":
        plan, wall, cpu = _timed(
            llmmap_plan, domain, problem, timeout, timeout=timeout, label=planner
        )
    else:
        plan, wall, cpu = _timed(
            fd_plan, domain, problem, _FD_ENGINES[planner], timeout=timeout, label=planner
        )
    if isinstance(plan, LlmmapError):
        return Measurement(
            **base, ok=False, error=f"{type(plan).__name__}: {plan}", wall_s=wall, cpu_s=cpu
        )
    if planner == "llmmap":
        report = execute_problem(domain, problem, plan)
        fault = None if report.success else str(report.failure)
        return Measurement(
            **base,
            ok=report.success,
            error=fault,
            wall_s=wall,
            cpu_s=cpu,
            makespan=plan.makespan,
            proven=plan.stats.makespan_optimal,
            length=len(plan.actions),
        )
    actions, proven = plan
    fault = first_fault(problem.init, problem.goal, [[a] for a in actions])
    return Measurement(
        **base,
        ok=fault is None,
        error=fault,
        wall_s=wall,
        cpu_s=cpu,
        proven=proven,
        length=len(actions),
    )


def _cell(rows: dict[str, Measurement], planner: str) -> list[str]:
    r = rows.get(planner)
    if r is None:
        return ["", ""]
    if not r.ok:
        kind = (r.error or "failed").split(":")[0]
        return [f"— ({'timeout' if kind == 'PlannerTimeout' else kind})", f"{r.wall_s:.2f}"]
    return [str(r.length), f"{r.wall_s:.2f}"]


def table(rows: list[Measurement]) -> str:
    head = (
        "| instance | makespan | proven? | planner s | cpu s | FD lama length | FD lama s "
        "| FD opt length | FD opt s | known minimal makespan |"
    )
    lines = [head, "|" + "---|" * 10]
    by_instance: dict[str, dict[str, Measurement]] = {}
    for r in rows:
        by_instance.setdefault(r.instance, {})[r.planner] = r
    for name, runs in by_instance.items():
        ours = runs.get("llmmap")
        if ours is not None and ours.ok:
            mine = [str(ours.makespan), "yes" if ours.proven else "no"]
            mine += [f"{ours.wall_s:.2f}", f"{ours.cpu_s:.2f}"]
        elif ours is not None:
            kind = (ours.error or "failed").split(":")[0]
            mine = [
                f"— ({'timeout' if kind == 'PlannerTimeout' else kind})",
                "",
                f"{ours.wall_s:.2f}",
                f"{ours.cpu_s:.2f}",
            ]
        else:
            mine = ["", "", "", ""]
        known = KNOWN_MAKESPAN.get(name)
        cells = [name, *mine, *_cell(runs, "fd-lama"), *_cell(runs, "fd-opt")]
        cells.append("" if known is None else str(known))
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines)


def save(out: str, machine: str, settings: dict, rows: list[Measurement]) -> None:
    """Write every measurement so far: a run that stops early keeps what it measured."""
    data = {"machine": machine, "settings": settings, "rows": [r.model_dump() for r in rows]}
    tmp = Path(out + ".tmp")
    tmp.write_text(json.dumps(data, indent=1))
    tmp.replace(out)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--ipc-dir", default=os.environ.get("LLMMAP_IPC_DIR", str(DEFAULT_DIR)))
    parser.add_argument("--instances", default=",".join(DEFAULT_INSTANCES), help="FOLDER/NAME,...")
    parser.add_argument("--planners", default=",".join(PLANNERS))
    parser.add_argument("--timeout", type=float, default=60.0)
    parser.add_argument("--costs", action="store_true", help="keep action costs (default: ignored)")
    parser.add_argument("--out", default="bench-ipc.json")
    args = parser.parse_args()
    root = Path(args.ipc_dir)
    planners = args.planners.split(",")
    if any(p != "llmmap" for p in planners):
        # Imported once here, so that the forked children do not each pay for it.
        from llmmap.plan.unified import require, up_environment

        up_environment("fast-downward")
        require("up_fast_downward", "fast-downward")
    machine = f"{platform.machine()}, Python {platform.python_version()}, {os.cpu_count()} cores"
    settings = {"timeout_s": args.timeout, "costs": args.costs, "planners": planners}
    rows: list[Measurement] = []
    for name in args.instances.split(","):
        folder, instance = name.split("/")
        domain, problem = load(
            (root / folder / "domain.pddl").read_text(),
            (root / folder / f"{instance}.pddl").read_text(),
        )
        if not args.costs:
            problem = dataclasses.replace(problem, minimize_cost=False)
        for planner in planners:
            rows.append(measure(name, planner, domain, problem, args.timeout))
            save(args.out, machine, settings, rows)
            r = rows[-1]
            print(
                f"{name} {planner}: ok={r.ok} makespan={r.makespan} length={r.length} "
                f"wall={r.wall_s:.2f} cpu={r.cpu_s:.2f}"
                + (f" ({r.error.splitlines()[0]})" if r.error else ""),
                file=sys.stderr,
                flush=True,
            )
    costs = "kept" if args.costs else "ignored"
    print(f"## IPC instances ({machine}, timeout {args.timeout:g} s, action costs {costs})\n")
    print(table(rows))
    print(f"\nwrote {args.out}", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
