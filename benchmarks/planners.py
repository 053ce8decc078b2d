"""Planner benchmark: every planner on the same paper instances in one run, so ratios are fair.

    python benchmarks/planners.py                       # all planners, 4 families x seeds 0-19
    python benchmarks/planners.py --planners optimal,seq-deorder --seeds 5 --scaling 6,8,10
    python benchmarks/planners.py --parallel free       # the paper's step rule

For each family and seed the problem is the one the built-in writer produces; every planner
gets it with the same deadline and the same step rule (`--parallel`, default safe), and every
plan is executed against the true task under that rule. Prints Markdown tables and writes
every measurement as JSON.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import resource
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from pydantic import BaseModel

from llmmap.domain import bimanual_domain
from llmmap.errors import LlmmapError
from llmmap.execute.ground_truth import validate
from llmmap.pipeline import problem_name
from llmmap.plan.parallel import DEFAULT_MODE, PARALLEL_MODES, ParallelRule
from llmmap.plan.planners import get_planner
from llmmap.problem.writer import get_writer
from llmmap.tasks.model import Task
from llmmap.tasks.registry import PAPER_FAMILIES, generate
from llmmap.tasks.stackblock import stackblock_task


class Measurement(BaseModel):
    family: str
    seed: int
    planner: str
    ok: bool
    error: str | None = None
    planner_s: float | None = None
    cpu_s: float | None = None  # CPU seconds of this process and its children for the call
    wall_s: float
    makespan: int | None = None
    actions: int | None = None
    optimal: bool = False
    actions_minimal: bool = False
    lower_bound: int | None = None


def measure(task: Task, planner: str, timeout: float, parallel: str = DEFAULT_MODE) -> Measurement:
    domain = bimanual_domain()
    problem = get_writer("builtin").write(task.scene, task.instruction, problem_name(task))
    rule = ParallelRule.from_scene(task.scene, parallel)
    start = time.perf_counter()
    cpu_start = cpu_seconds()
    base = {"family": task.family, "seed": task.seed, "planner": planner}
    try:
        plan = get_planner(planner).solve(domain, problem, timeout, rule)
    except LlmmapError as e:
        return Measurement(
            **base, ok=False, error=f"{type(e).__name__}: {e}", wall_s=time.perf_counter() - start
        )
    wall = time.perf_counter() - start
    cpu = cpu_seconds() - cpu_start
    report = validate(task, plan, parallel)
    return Measurement(
        **base,
        ok=report.success,
        error=None if report.success else str(report.failure),
        planner_s=plan.stats.planner_s,
        cpu_s=cpu,
        wall_s=wall,
        makespan=plan.makespan,
        actions=len(plan.actions),
        optimal=plan.stats.makespan_optimal,
        actions_minimal=plan.stats.actions_minimal,
        lower_bound=plan.stats.makespan_lower_bound,
    )


def cpu_seconds() -> float:
    """CPU time of this process and its reaped children: on a shared machine it varies far
    less than wall time.  The planners' child processes are reaped before they return."""
    own = resource.getrusage(resource.RUSAGE_SELF)
    kids = resource.getrusage(resource.RUSAGE_CHILDREN)
    return own.ru_utime + own.ru_stime + kids.ru_utime + kids.ru_stime


def quantile(values: list[float], q: float) -> float:
    ordered = sorted(values)
    return ordered[min(len(ordered) - 1, round(q * (len(ordered) - 1)))]


def summary_table(rows: list[Measurement], families: list[str], planners: list[str]) -> str:
    lines = [
        "| family | planner | solved | planner s median | p90 | CPU s median | makespan mean "
        "| actions mean | makespan proven minimal | actions proven fewest |",
        "|---|---|---|---|---|---|---|---|---|---|",
    ]
    for family in families:
        for planner in planners:
            cell = [r for r in rows if r.family == family and r.planner == planner]
            ok = [r for r in cell if r.ok]
            if not cell:
                continue
            times = [r.planner_s for r in ok if r.planner_s is not None]
            med = f"{statistics.median(times):.3f}" if times else "–"
            p90 = f"{quantile(times, 0.9):.3f}" if times else "–"
            cpus = [r.cpu_s for r in ok if r.cpu_s is not None]
            cpu = f"{statistics.median(cpus):.3f}" if cpus else "–"
            span = f"{statistics.mean(r.makespan for r in ok):.2f}" if ok else "–"
            acts = f"{statistics.mean(r.actions for r in ok):.1f}" if ok else "–"
            opt = sum(r.optimal for r in ok)
            fewest = sum(r.actions_minimal for r in ok)
            lines.append(
                f"| {family} | {planner} | {len(ok)}/{len(cell)} | {med} | {p90} | {cpu} | "
                f"{span} | {acts} | {opt}/{len(cell)} | {fewest}/{len(cell)} |"
            )
    return "\n".join(lines)


def comparison_table(
    rows: list[Measurement], families: list[str], others: list[str], timeout: float
) -> str:
    """Per family: optimal against each other planner on the instances both solved; where
    only the optimal planner solved one, the other's time counts as the time limit in the
    second ratio (a lower bound on the real one)."""
    lines = [
        "| family | against | both solved | it failed | time ratio (median of per-instance) "
        "| counting its failures as the limit | optimal makespan longer | shorter "
        "| PSRR % vs it |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    by_key = {(r.family, r.seed, r.planner): r for r in rows}
    for family in families:
        for other in others:
            # The other planner's runs where the optimal planner solved the same instance.
            matched = [
                (m, r)
                for r in rows
                if r.family == family
                and r.planner == other
                and (m := by_key.get((family, r.seed, "optimal"))) is not None
                and m.ok
            ]
            pairs = [(m, o) for m, o in matched if o.ok]
            failed = [m for m, o in matched if not o.ok]
            if not pairs:
                continue
            ratios = [o.planner_s / m.planner_s for m, o in pairs if m.planner_s and o.planner_s]
            bounded = ratios + [timeout / m.planner_s for m in failed if m.planner_s]
            longer = sum(m.makespan > o.makespan for m, o in pairs)
            shorter = sum(m.makespan < o.makespan for m, o in pairs)
            psrr = statistics.mean((o.makespan - m.makespan) / o.makespan * 100 for m, o in pairs)
            ratio = f"{statistics.median(ratios):.1f}x" if ratios else "–"
            with_failures = f"{statistics.median(bounded):.1f}x" if bounded else "–"
            lines.append(
                f"| {family} | {other} | {len(pairs)} | {len(failed)} | {ratio} | "
                f"{with_failures} | {longer} | {shorter} | {psrr:.1f} |"
            )
    return "\n".join(lines)


class ProcessTime(BaseModel):
    wall_s: float
    cpu_s: float  # the process and everything it started


def cli_process_times(
    families: list[str], seeds: int, parallel: str, bytecode: bool = True
) -> list[ProcessTime]:
    """Wall and CPU time of whole `llmmap plan` processes, Python start-up included.

    With `bytecode`, the processes share a bytecode cache in a temporary folder, filled by one
    run before the timed ones, as an installed package's is when pip compiles it; without it,
    what the environment says (PYTHONDONTWRITEBYTECODE=1 compiles llmmap's source in every
    process, about 0.1 s)."""
    with tempfile.TemporaryDirectory(prefix="llmmap-pycache-") as cache:
        env = dict(os.environ)
        if bytecode:
            env.pop("PYTHONDONTWRITEBYTECODE", None)
            env["PYTHONPYCACHEPREFIX"] = cache
            _plan_process(families[0], 0, parallel, env)
        times = []
        for family in families:
            for seed in range(seeds):
                start = time.perf_counter()
                cpu_start = cpu_seconds()
                _plan_process(family, seed, parallel, env)
                times.append(
                    ProcessTime(
                        wall_s=time.perf_counter() - start, cpu_s=cpu_seconds() - cpu_start
                    )
                )
    return times


def _plan_process(family: str, seed: int, parallel: str, env: dict[str, str]) -> None:
    command = ["plan", "--task", family, "--seed", str(seed), "--parallel", parallel]
    subprocess.run(
        [sys.executable, "-m", "llmmap.cli", *command],
        capture_output=True,
        check=False,
        timeout=300,
        env=env,
    )


def differences(rows: list[Measurement], expected_file: str) -> list[str]:
    """Name every instance whose makespan, action count or proofs differ from an earlier run's
    JSON (e.g. one made on main before a change to the planner)."""
    earlier = json.loads(Path(expected_file).read_text())
    before = {
        (r["family"], r["seed"], r["planner"]): r for r in earlier["rows"] + earlier["scaling"]
    }
    out = []
    for r in rows:
        old = before.get((r.family, r.seed, r.planner))
        if old is None:
            continue
        for field in ("ok", "makespan", "actions", "optimal", "actions_minimal"):
            if old[field] != getattr(r, field):
                out.append(
                    f"{r.family} seed {r.seed} {r.planner}: {field} {old[field]} -> "
                    f"{getattr(r, field)}"
                )
    return out


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument(
        "--planners", default="optimal,sequential,seq-deorder,seq-deorder-bfws,fmap"
    )
    parser.add_argument("--families", default=",".join(PAPER_FAMILIES))
    parser.add_argument("--seeds", type=int, default=20)
    parser.add_argument("--timeout", type=float, default=60.0)
    parser.add_argument(
        "--parallel",
        choices=PARALLEL_MODES,
        default=DEFAULT_MODE,
        help="the step rule of every planner and of the executor (default %(default)s)",
    )
    parser.add_argument(
        "--scaling",
        default="6,8,10",
        help="StackBlock sizes in 2 piles for the scaling table ('' for none)",
    )
    parser.add_argument("--scaling-planners", default="optimal,seq-deorder")
    parser.add_argument(
        "--process-seeds",
        type=int,
        default=5,
        help="seeds per family for the whole-process timing (0 to skip)",
    )
    parser.add_argument(
        "--no-bytecode-cache",
        action="store_true",
        help="whole processes compile llmmap's source each time if the environment says so "
        "(PYTHONDONTWRITEBYTECODE), instead of sharing a bytecode cache",
    )
    parser.add_argument("--out", default="bench-planners.json")
    parser.add_argument(
        "--expect",
        metavar="JSON",
        help="an earlier run's JSON: list every instance whose makespan, actions or proofs "
        "differ from it, and exit 1 if any does",
    )
    args = parser.parse_args()
    planners = args.planners.split(",")
    families = args.families.split(",")
    rows: list[Measurement] = []
    machine = f"{platform.machine()}, {platform.python_version()}, {_cores()} cores"
    # Planner by planner: once a planner's library is imported (unified-planning for FMAP and
    # Fast Downward), every planner child this process forks gets slower, its bigger memory
    # copied on write; the optimal planner's StackBlock-5 median rose by about 15 % in one
    # process after `import unified_planning`.
    for planner in planners:
        for family in families:
            for seed in range(args.seeds):
                rows.append(measure(generate(family, seed), planner, args.timeout, args.parallel))
                r = rows[-1]
                save(args.out, machine, rows, [], [], args.parallel)
                print(
                    f"{family} {seed} {planner}: ok={r.ok} makespan={r.makespan} "
                    f"planner_s={r.planner_s}",
                    file=sys.stderr,
                    flush=True,
                )
    scaling: list[Measurement] = []
    for n in filter(None, args.scaling.split(",")):
        for seed in range(args.seeds if args.seeds < 5 else 5):
            task = stackblock_task(seed, int(n))
            for planner in args.scaling_planners.split(","):
                scaling.append(measure(task, planner, args.timeout, args.parallel))
                save(args.out, machine, rows, scaling, [], args.parallel)
                print(
                    f"scaling {n} {seed} {planner}: ok={scaling[-1].ok} "
                    f"planner_s={scaling[-1].planner_s}",
                    file=sys.stderr,
                    flush=True,
                )
    process = (
        cli_process_times(
            families, args.process_seeds, args.parallel, not args.no_bytecode_cache
        )
        if args.process_seeds
        else []
    )
    print(
        f"## Planners on the paper's instances (seeds 0–{args.seeds - 1}, {machine}, "
        f"timeout {args.timeout:g} s, --parallel {args.parallel})\n"
    )
    print(summary_table(rows, families, planners))
    others = [p for p in planners if p != "optimal"]
    if "optimal" in planners and others:
        print("\n## The optimal planner against the others\n")
        print(comparison_table(rows, families, others, args.timeout))
    if scaling:
        # In the order of --scaling; the families are named by the generator (stackblock-8x2).
        sizes = list(dict.fromkeys(r.family for r in scaling))
        print("\n## Scaling: StackBlock in 2 piles\n")
        print(summary_table(scaling, sizes, args.scaling_planners.split(",")))
    if process:
        wall = [p.wall_s for p in process]
        cpu = [p.cpu_s for p in process]
        print(
            f"\nWhole `llmmap plan` process (default planner, {len(process)} runs): median "
            f"{statistics.median(wall):.2f} s, p90 {quantile(wall, 0.9):.2f} s; CPU median "
            f"{statistics.median(cpu):.2f} s"
            + ("; bytecode compiled each time" if args.no_bytecode_cache else "; bytecode cached")
        )
    save(args.out, machine, rows, scaling, process, args.parallel)
    print(f"\nwrote {args.out}", file=sys.stderr)
    if args.expect:
        changed = differences(rows + scaling, args.expect)
        print(f"\n{len(changed)} differences from {args.expect}")
        for line in changed:
            print(f"- {line}")
        return 1 if changed else 0
    return 0


def save(
    out: str,
    machine: str,
    rows: list[Measurement],
    scaling: list[Measurement],
    process: list[ProcessTime],
    parallel: str,
) -> None:
    """Write every measurement so far: a long run that stops early keeps what it measured."""
    data = {
        "machine": machine,
        "parallel": parallel,
        "rows": [r.model_dump() for r in rows],
        "scaling": [r.model_dump() for r in scaling],
        "process": [p.model_dump() for p in process],
    }
    tmp = Path(out + ".tmp")
    tmp.write_text(json.dumps(data, indent=1))
    tmp.replace(out)


def _cores() -> int:
    import os

    return os.cpu_count() or 1


if __name__ == "__main__":
    sys.exit(main())
