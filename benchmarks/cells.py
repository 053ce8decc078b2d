"""Robot cells benchmark: what more hands buy, measured side by side in one run.

    python benchmarks/cells.py                                 # all three parts, as in README
    python benchmarks/cells.py --parts a --seeds 0-9 --fmap-timeout 60
    python benchmarks/cells.py --parts c --blocks 4,6 --scaling-seeds 0-1 --cells nicol,three-arm

(a) dual-nicol StackBlock-8 in two piles (stackblock-8x2): makespan, whether it is proven
    minimal and planner time of the default optimal planner against FMAP (one agent per
    hand); a failed or timed-out FMAP counts at its limit.
(b) PSRR on the same stacking tasks (the same blocks and piles, laid out on each cell):
    each cell's optimal makespan against `sequential` on that cell, and 4 hands (dual-nicol)
    and 3 hands (three-arm) against 2 hands (nicol).
(c) scaling: hands (2, 3, 4 = nicol, three-arm, dual-nicol) x blocks (4, 6, 8, 10), two
    even piles: planner time and makespan.

Every problem is the scene's initial state with the task's true goal (the answer key), so
the figures are the planners', not the reader's.  Every plan is executed against the true
task under the step rule (`--parallel`, default safe).  Planner time is wall seconds of the
solve call and CPU seconds of this process and its reaped children (`RUSAGE_CHILDREN`),
which a busy machine disturbs less.  Prints Markdown tables and writes every measurement
as JSON (`--out`).
"""

from __future__ import annotations

import argparse
import json
import platform
import resource
import statistics
import sys
import time
from collections.abc import Sequence
from datetime import UTC, datetime
from pathlib import Path

from pydantic import BaseModel

from llmmap.domain import bimanual_domain
from llmmap.errors import InputError, LlmmapError
from llmmap.execute.ground_truth import validate
from llmmap.pddl.parser import parse_goal
from llmmap.pipeline import problem_name
from llmmap.plan.parallel import DEFAULT_MODE, PARALLEL_MODES, ParallelRule
from llmmap.plan.planners import get_planner
from llmmap.problem.writer import scene_problem
from llmmap.scene.cells import shipped_cell
from llmmap.tasks.registry import generate

PARTS = ("a", "b", "c")
DUAL = "dual-nicol"
HANDS_CELLS = ("nicol", "three-arm", "dual-nicol")  # 2, 3 and 4 hands
OPTIMAL, SEQUENTIAL, FMAP = "optimal", "sequential", "fmap"


class Measurement(BaseModel):
    family: str
    cell: str
    hands: int
    seed: int
    planner: str
    limit_s: float
    ok: bool
    error: str | None = None
    planner_s: float | None = None  # the planner's own seconds (plan.stats)
    wall_s: float  # around the solve call
    cpu_s: float  # this process and its reaped children, for the solve call
    makespan: int | None = None
    actions: int | None = None
    optimal: bool = False

    @property
    def time_at_limit(self) -> float:
        """Its wall time, or the limit when it failed: how a failed FMAP counts."""
        return self.wall_s if self.ok else self.limit_s


def cpu_seconds() -> float:
    own = resource.getrusage(resource.RUSAGE_SELF)
    kids = resource.getrusage(resource.RUSAGE_CHILDREN)
    return own.ru_utime + own.ru_stime + kids.ru_utime + kids.ru_stime


class Runner:
    """Plans each (family, cell, seed, planner) once; the parts share the measurements."""

    def __init__(self, parallel: str, timeouts: dict[str, float], log) -> None:
        self.parallel = parallel
        self.timeouts = timeouts
        self.log = log
        self.done: dict[tuple[str, str, int, str], Measurement] = {}

    def measure(self, family: str, cell: str, seed: int, planner: str) -> Measurement:
        key = (family, cell, seed, planner)
        if key not in self.done:
            self.done[key] = self._measure(*key)
            m = self.done[key]
            got = f"{m.makespan} steps, {m.wall_s:.2f} s" if m.ok else f"failed: {m.error}"
            self.log(f"{family} {cell} seed {seed} {planner}: {got}")
        return self.done[key]

    def _measure(self, family: str, cell: str, seed: int, planner: str) -> Measurement:
        task = generate(family, seed, cell)
        problem = scene_problem(
            task.scene, parse_goal(task.goal_pddl), problem_name(task), "answer key"
        )
        rule = ParallelRule.from_scene(task.scene, self.parallel)
        limit = self.timeouts.get(planner, self.timeouts[OPTIMAL])
        base = {
            "family": family,
            "cell": cell,
            "hands": len(shipped_cell(cell).cell.hands),
            "seed": seed,
            "planner": planner,
            "limit_s": limit,
        }
        start, cpu_start = time.perf_counter(), cpu_seconds()
        try:
            plan = get_planner(planner).solve(bimanual_domain(), problem, limit, rule)
        except LlmmapError as e:
            wall, cpu = time.perf_counter() - start, cpu_seconds() - cpu_start
            error = f"{type(e).__name__}: {e}"
            return Measurement(**base, ok=False, error=error, wall_s=wall, cpu_s=cpu)
        wall, cpu = time.perf_counter() - start, cpu_seconds() - cpu_start
        report = validate(task, plan, self.parallel)
        return Measurement(
            **base,
            ok=report.success,
            error=None if report.success else f"executor: {report.failure}",
            planner_s=plan.stats.planner_s,
            wall_s=wall,
            cpu_s=cpu,
            makespan=plan.makespan,
            actions=len(plan.actions),
            optimal=plan.stats.makespan_optimal,
        )


def median(values: Sequence[float]) -> str:
    return f"{statistics.median(values):.2f}" if values else "–"


def mean(values: Sequence[float], digits: int = 2) -> str:
    return f"{statistics.mean(values):.{digits}f}" if values else "–"


def part_a(run: Runner, seeds: Sequence[int], family: str) -> str:
    lines = [
        f"### (a) {DUAL} {family}: optimal against FMAP (4 agents)",
        "",
        "| seed | optimal steps | proven minimal | optimal s | optimal CPU s | FMAP steps "
        "| FMAP s (limit if failed) | ratio |",
        "|---|---|---|---|---|---|---|---|",
    ]
    # Every optimal run first: FMAP's library, once imported, makes each planner child this
    # process forks slower (its bigger memory is copied on write; about 15 % on StackBlock-5).
    for seed in seeds:
        run.measure(family, DUAL, seed, OPTIMAL)
    pairs = []
    for seed in seeds:
        opt = run.measure(family, DUAL, seed, OPTIMAL)
        fmap = run.measure(family, DUAL, seed, FMAP)
        pairs.append((opt, fmap))
        ratio = f"{fmap.time_at_limit / opt.wall_s:.1f}x" if opt.ok else "–"
        fmap_steps = str(fmap.makespan) if fmap.ok else f"failed ({_kind(fmap.error)})"
        lines.append(
            f"| {seed} | {opt.makespan if opt.ok else 'failed'} | {'yes' if opt.optimal else 'no'} "
            f"| {opt.wall_s:.2f} | {opt.cpu_s:.2f} | {fmap_steps} | {fmap.time_at_limit:.2f} "
            f"| {ratio} |"
        )
    solved = [o for o, _ in pairs if o.ok]
    opt_times = [o.wall_s for o in solved]
    fmap_times = [f.time_at_limit for _, f in pairs]
    ratios = [f.time_at_limit / o.wall_s for o, f in pairs if o.ok]
    fmap_ok = sum(f.ok for _, f in pairs)
    lines += [
        "",
        f"optimal: {len(solved)}/{len(pairs)} solved, {sum(o.optimal for o in solved)} proven "
        f"minimal, median {median(opt_times)} s (CPU {median([o.cpu_s for o in solved])} s); "
        f"FMAP: {fmap_ok}/{len(pairs)} solved, median {median(fmap_times)} s counting failures "
        f"at the limit; time ratio FMAP/optimal: median of per-instance {median(ratios)}x, "
        f"of medians "
        + (
            f"{statistics.median(fmap_times) / statistics.median(opt_times):.1f}x"
            if opt_times
            else "–"
        ),
    ]
    return "\n".join(lines)


def _kind(error: str | None) -> str:
    return (error or "").split(":")[0]


def psrr(longer: int, shorter: int) -> float:
    """The planning step reduction rate of the paper: (N_P - N_MAP) / N_P, in percent."""
    return 100.0 * (longer - shorter) / longer


def sequential_steps(optimal: Measurement, sequential: Measurement) -> tuple[int, bool]:
    """Return the fewest steps one action at a time that is known, and whether it is proven:
    the sequential planner's plan, or the optimal plan's actions in a row when that is
    shorter (any parallel plan's steps serialise)."""
    found = [sequential.makespan] if sequential.ok and sequential.makespan is not None else []
    found += [optimal.actions] if optimal.actions is not None else []
    proven = bool(sequential.ok and sequential.optimal)
    return min(found), proven


def part_b(run: Runner, seeds: Sequence[int], families: Sequence[str], cells: Sequence[str]):
    lines = [
        "### (b) PSRR: more hands against 2 hands and against sequential",
        "",
        "| family | cell | hands | solved | makespan mean | sequential mean | sequential proven "
        "| PSRR % vs sequential | PSRR % vs nicol (2 hands) |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    for family in families:
        for cell in cells:
            rows = [
                (
                    run.measure(family, cell, s, OPTIMAL),
                    run.measure(family, cell, s, SEQUENTIAL),
                    run.measure(family, "nicol", s, OPTIMAL),
                )
                for s in seeds
            ]
            solved = [(o, sequential_steps(o, q)) for o, q, _ in rows if o.ok]
            vs_seq = [psrr(steps, o.makespan) for o, (steps, _) in solved]
            vs_two = [psrr(n.makespan, o.makespan) for o, _, n in rows if o.ok and n.ok]
            vs_two_text = "–" if cell == "nicol" else mean(vs_two, 1)
            proven = sum(p for _, (_, p) in solved)
            lines.append(
                f"| {family} | {cell} | {rows[0][0].hands} | {len(solved)}/{len(rows)} "
                f"| {mean([o.makespan for o, _ in solved])} "
                f"| {mean([steps for _, (steps, _) in solved])} | {proven}/{len(solved)} "
                f"| {mean(vs_seq, 1)} | {vs_two_text} |"
            )
    lines += [
        "",
        "PSRR = (N_other − N) / N_other × 100 %, the mean over the seeds the optimal planner "
        "solved; sequential is one action per step on the same cell: the sequential planner's "
        "plan, or the optimal plan's actions one after another when that is shorter.  Where "
        "its minimum is not proven, that is an upper bound and the PSRR against it may be "
        "overstated.  Against nicol: the same blocks and piles (same family and seed) laid out "
        "on NICOL's table, over the seeds both solved.",
    ]
    return "\n".join(lines)


def part_c(run: Runner, seeds: Sequence[int], blocks: Sequence[int], cells: Sequence[str]):
    lines = [
        "### (c) Scaling: hands x blocks (two even piles), optimal planner",
        "",
        "| hands (cell) | blocks | solved | proven minimal | planner s median | CPU s median "
        "| makespan mean |",
        "|---|---|---|---|---|---|---|",
    ]
    for cell in cells:
        for n in blocks:
            family = f"stackblock-{n}x2"
            rows = [run.measure(family, cell, s, OPTIMAL) for s in seeds]
            ok = [r for r in rows if r.ok]
            lines.append(
                f"| {rows[0].hands} ({cell}) | {n} | {len(ok)}/{len(rows)} "
                f"| {sum(r.optimal for r in ok)}/{len(rows)} | {median([r.wall_s for r in ok])} "
                f"| {median([r.cpu_s for r in ok])} | {mean([r.makespan for r in ok])} |"
            )
    return "\n".join(lines)


def seed_list(text: str) -> list[int]:
    """'0-9' is seeds 0 to 9, '0,2,5' those three, '3' seed 3 alone."""
    try:
        if "-" in text:
            lo, hi = (int(s) for s in text.split("-"))
            seeds = list(range(lo, hi + 1))
        else:
            seeds = [int(s) for s in text.split(",") if s.strip()]
    except ValueError:
        seeds = []
    if not seeds:
        raise argparse.ArgumentTypeError(f"seeds like 0-9, 0,2,5 or 3; not {text!r}")
    return seeds


def names(text: str) -> list[str]:
    return [n.strip() for n in text.split(",") if n.strip()]


def main(argv: Sequence[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--parts", type=names, default=list(PARTS), help="of a,b,c (default all)")
    p.add_argument("--seeds", type=seed_list, default=list(range(10)), help="(a), (b): 0-9")
    p.add_argument("--scaling-seeds", type=seed_list, default=list(range(3)), help="(c): 0-2")
    p.add_argument("--family", default="stackblock-8x2", help="(a), default %(default)s")
    p.add_argument(
        "--psrr-families", type=names, default=["stackblock-8x2"], help="(b), default %(default)s"
    )
    p.add_argument("--blocks", type=lambda t: [int(n) for n in names(t)], default=[4, 6, 8, 10])
    p.add_argument("--cells", type=names, default=list(HANDS_CELLS), help="(b), (c)")
    p.add_argument("--timeout", type=float, default=60.0, help="the optimal planner's limit, s")
    p.add_argument(
        "--sequential-timeout", type=float, default=120.0, help="sequential's limit, s (b)"
    )
    p.add_argument("--fmap-timeout", type=float, default=60.0, help="FMAP's limit, s")
    p.add_argument("--parallel", choices=PARALLEL_MODES, default=DEFAULT_MODE)
    p.add_argument("--out", default="cells-bench.json", help="JSON of every measurement")
    args = p.parse_args(argv)
    unknown = [part for part in args.parts if part not in PARTS]
    if unknown:
        p.error(f"unknown part {unknown[0]!r}; the parts are a, b, c")
    try:
        for cell in args.cells:
            shipped_cell(cell)
    except InputError as e:
        p.error(str(e))

    def log(line: str) -> None:
        print(line, file=sys.stderr, flush=True)

    timeouts = {OPTIMAL: args.timeout, SEQUENTIAL: args.sequential_timeout, FMAP: args.fmap_timeout}
    run = Runner(args.parallel, timeouts, log)
    # Measured in the order c, b, a, so that no optimal run comes after FMAP's (part a's)
    # library is imported; printed a, b, c.
    tables: dict[str, str] = {}
    if "c" in args.parts:
        tables["c"] = part_c(run, args.scaling_seeds, args.blocks, args.cells)
    if "b" in args.parts:
        tables["b"] = part_b(run, args.seeds, args.psrr_families, args.cells)
    if "a" in args.parts:
        tables["a"] = part_a(run, args.seeds, args.family)
    print("\n\n".join(tables[part] for part in PARTS if part in tables))
    record = {
        "when": datetime.now(UTC).isoformat(timespec="seconds"),
        "machine": f"{platform.machine()}, Python {platform.python_version()}",
        "command": " ".join(["python", "benchmarks/cells.py", *(argv or sys.argv[1:])]),
        "parallel": args.parallel,
        "tables": tables,
        "measurements": [m.model_dump() for m in run.done.values()],
    }
    Path(args.out).write_text(json.dumps(record, indent=1) + "\n")
    print(f"\nwrote {args.out}", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
