"""Simulator benchmark: plans of the paper's instances run on the simulated arms.

    python benchmarks/simulate.py                                  # 4 families x seeds 0-19
    python benchmarks/simulate.py --families stackblock-5 --seeds 5 --planner optimal
    python benchmarks/simulate.py --parallel free                  # where plan_task has it
    python benchmarks/simulate.py --parallel safe --clearance 0.2  # another arms-cross clearance
    python benchmarks/simulate.py --parallel safe --plans plans/   # the same plans next time
    python benchmarks/simulate.py --parallel safe --against sequential  # PSRR in sim seconds
    python benchmarks/simulate.py --cell dual-nicol --families handover-chain,stackblock-8x2 \
        --seeds 10 --parallel safe --plans plans/   # another cell's arms, one Panda per hand

Each instance is planned with the built-in writer and the chosen planner, checked by the
symbolic executor, then simulated without pictures.  Prints Markdown (symbolic and
simulator success, arm-arm contact ticks, simulated, wall and CPU seconds per plan, the
neighbouring hands' lateral gap that kept the arms apart) and writes every run as JSON after
each one.  `--cell` runs the families on another shipped cell (those laid out for any cell).
"""

from __future__ import annotations

import argparse
import inspect
import json
import platform
import resource
import statistics
import sys
import time
from pathlib import Path

from pydantic import BaseModel

from llmmap.errors import LlmmapError
from llmmap.pipeline import plan_task
from llmmap.plan.model import ParallelPlan
from llmmap.scene.cells import DEFAULT_CELL
from llmmap.simulate import simulator
from llmmap.tasks.registry import PAPER_FAMILIES, generate


class Run(BaseModel):
    family: str
    cell: str = DEFAULT_CELL
    seed: int
    planner: str
    parallel: str | None
    makespan: int | None = None
    symbolic_success: bool = False
    sim_success: bool = False
    goal_reached: bool = False
    arm_arm_contacts: int = 0
    reach_failures: int = 0
    sim_s: float = 0.0
    wall_s: float = 0.0  # the simulation's wall seconds, no pictures
    cpu_s: float = 0.0  # the simulation's CPU seconds, this process
    first_failure: str | None = None
    # The least lateral gap (a hand's y minus its right neighbour's) over the steps where two
    # or more hands worked, split by whether arms touched in that step.
    gap_without_contact: float | None = None
    gap_with_contact: float | None = None


def _cpu() -> float:
    usage = resource.getrusage(resource.RUSAGE_SELF)
    return usage.ru_utime + usage.ru_stime


def _plan_kwargs(parallel: str | None) -> dict[str, str]:
    if parallel is None:
        return {}
    if "parallel" not in inspect.signature(plan_task).parameters:
        if parallel == "free":
            return {}  # this llmmap has only the paper's semantics
        sys.exit("--parallel safe: this llmmap's planners have no safe rule yet")
    return {"parallel": parallel}


def _plan_with_clearance(clearance: float) -> None:
    """Have the pipeline build its safe rule with another clearance, for this process only."""
    from llmmap.plan.parallel import ParallelRule

    build = ParallelRule.from_scene.__func__

    def from_scene(cls, scene, mode="safe", clearance_m=clearance):
        return build(cls, scene, mode, clearance_m)

    ParallelRule.from_scene = classmethod(from_scene)


class SavedPlan(BaseModel):
    """A plan as the benchmark planned it, with the executor's verdict: the planner may
    return another optimal plan each time, so a change of the simulator is best compared on
    the same plans (`--plans DIR`)."""

    plan: ParallelPlan
    symbolic_success: bool


def plan_path(plans: Path, task, cell: str, planner: str, parallel: str | None) -> Path:
    """Where `plans` keeps this task's plan; NICOL's names carry no cell, as they always had."""
    on = "" if cell == DEFAULT_CELL else f"{cell}-"
    return plans / f"{task.family}-{on}{task.seed}-{planner}-{parallel or 'default'}.json"


def planned(
    task, planner: str, parallel: str | None, plans: Path | None, cell: str = DEFAULT_CELL
) -> SavedPlan:
    """The task's plan: read from `plans` when it holds one, else planned (and saved there)."""
    path = None
    if plans is not None:
        path = plan_path(plans, task, cell, planner, parallel)
        if path.is_file():
            return SavedPlan.model_validate_json(path.read_text())
    run = plan_task(task, planner=planner, **_plan_kwargs(parallel))
    saved = SavedPlan(plan=run.plan, symbolic_success=run.report.success)
    if path is not None:
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(saved.model_dump_json(indent=1))
    return saved


def run_one(
    family: str,
    seed: int,
    planner: str,
    parallel: str | None,
    plans: Path | None = None,
    cell: str = DEFAULT_CELL,
) -> Run:
    task = generate(family, seed, cell)
    base = Run(family=family, cell=cell, seed=seed, planner=planner, parallel=parallel)
    try:
        run = planned(task, planner, parallel, plans, cell)
    except LlmmapError as e:
        return base.model_copy(update={"first_failure": f"planning: {e}"})
    start_wall, start_cpu = time.perf_counter(), _cpu()
    report = simulator().simulate(task, run.plan)
    wall, cpu = time.perf_counter() - start_wall, _cpu() - start_cpu
    both = [s for s in report.steps if len(s.actions) >= 2]
    clear = [s.hands_gap_y for s in both if not s.arm_arm_contacts]
    touched = [s.hands_gap_y for s in both if s.arm_arm_contacts]
    return base.model_copy(
        update={
            "makespan": run.plan.makespan,
            "symbolic_success": run.symbolic_success,
            "sim_success": report.success,
            "goal_reached": report.goal_reached,
            "arm_arm_contacts": report.arm_arm_contacts,
            "reach_failures": report.reach_failures,
            "sim_s": report.sim_s,
            "wall_s": round(wall, 3),
            "cpu_s": round(cpu, 3),
            "first_failure": report.failures[0] if report.failures else None,
            "gap_without_contact": min(clear) if clear else None,
            "gap_with_contact": max(touched) if touched else None,
        }
    )


def table(runs: list[Run]) -> str:
    """One row per family (and cell: a column of its own once a run is on another cell than
    NICOL, so that NICOL's table reads as it always did)."""
    on_cells = any(r.cell != DEFAULT_CELL for r in runs)
    lines = [
        "| family | " + ("cell | " if on_cells else "") + "runs | symbolic success | simulator "
        "success | goal reached | with arm-arm contact | contact ticks mean | reach failures | "
        "sim s mean | wall s mean | CPU s mean |",
        "|---|---|---|---|---|---|---|---|---|---|---|" + ("---|" if on_cells else ""),
    ]
    for family, cell in dict.fromkeys((r.family, r.cell) for r in runs):
        rs = [r for r in runs if (r.family, r.cell) == (family, cell)]
        n = len(rs)

        def mean(field: str, rs=rs) -> str:
            return f"{statistics.fmean(getattr(r, field) for r in rs):.2f}"

        lines.append(
            f"| {family} | " + (f"{cell} | " if on_cells else "") + f"{n} | "
            f"{sum(r.symbolic_success for r in rs)}/{n} | "
            f"{sum(r.sim_success for r in rs)}/{n} | {sum(r.goal_reached for r in rs)}/{n} | "
            f"{sum(r.arm_arm_contacts > 0 for r in rs)}/{n} | {mean('arm_arm_contacts')} | "
            f"{sum(r.reach_failures for r in rs)} | {mean('sim_s')} | {mean('wall_s')} | "
            f"{mean('cpu_s')} |"
        )
    return "\n".join(lines)


def reduction_table(runs: list[Run], planner: str, against: str) -> str:
    """The paper's PSRR in steps, (N_against - N) / N_against, and the same reduction in
    simulated seconds, mean over the instances whose plans both succeeded in the simulator:
    what the parallel steps save on the arms, not only on paper."""
    lines = [
        f"| family | both succeeded | steps mean {planner} | {against} | PSRR % in steps | "
        f"simulated s mean {planner} | {against} | reduction % in simulated s |",
        "|---|---|---|---|---|---|---|---|",
    ]
    by_key = {(r.family, r.seed, r.planner): r for r in runs}
    for family in dict.fromkeys(r.family for r in runs):
        pairs = [
            (r, by_key[(family, r.seed, against)])
            for r in runs
            if r.family == family and r.planner == planner and (family, r.seed, against) in by_key
        ]
        both = [(a, b) for a, b in pairs if a.sim_success and b.sim_success]
        if not both:
            lines.append(f"| {family} | 0/{len(pairs)} | – | – | – | – | – | – |")
            continue

        def rate(field: str, both=both) -> float:
            return statistics.fmean(
                100 * (getattr(b, field) - getattr(a, field)) / getattr(b, field) for a, b in both
            )

        def mean(field: str, i: int, both=both) -> float:
            return statistics.fmean(getattr(pair[i], field) for pair in both)

        lines.append(
            f"| {family} | {len(both)}/{len(pairs)} | {mean('makespan', 0):.2f} | "
            f"{mean('makespan', 1):.2f} | {rate('makespan'):.1f} | {mean('sim_s', 0):.2f} | "
            f"{mean('sim_s', 1):.2f} | {rate('sim_s'):.1f} |"
        )
    return "\n".join(lines)


def gaps(runs: list[Run]) -> str:
    clear = [r.gap_without_contact for r in runs if r.gap_without_contact is not None]
    touched = [r.gap_with_contact for r in runs if r.gap_with_contact is not None]
    steps = "two-hand steps" if all(r.cell == DEFAULT_CELL for r in runs) else (
        "steps of two or more hands, of neighbours"
    )
    text = f"Least left-minus-right hand gap (y) in {steps}: "
    text += f"without arm-arm contact {min(clear):.3f} m" if clear else "no contact-free step"
    text += f"; largest in a step with contact {max(touched):.3f} m" if touched else ""
    return text


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument(
        "--families",
        default=",".join(PAPER_FAMILIES),
        help="comma-separated task families (default the paper's four; on another --cell, "
        "those laid out for any cell: handover-chain, stackblock-N, stackblock-NxK, ...)",
    )
    parser.add_argument(
        "--cell", default=DEFAULT_CELL, help=f"shipped robot cell (default {DEFAULT_CELL})"
    )
    parser.add_argument("--seeds", type=int, default=20, help="seeds 0..N-1 (default 20)")
    parser.add_argument("--planner", default="optimal")
    parser.add_argument(
        "--against",
        default=None,
        help="also plan and simulate every instance with this planner (e.g. sequential) and "
        "print the PSRR in steps and the reduction in simulated seconds against it",
    )
    parser.add_argument("--parallel", choices=("safe", "free"), default=None)
    parser.add_argument("--out", default="bench-simulate.json")
    parser.add_argument(
        "--clearance",
        type=float,
        default=None,
        help="plan `safe` with this arms-cross clearance (m) instead of llmmap's constant, "
        "to measure which clearance the simulator needs",
    )
    parser.add_argument(
        "--plans",
        type=Path,
        default=None,
        help="folder of plans: each instance's plan is read from it when there, else planned "
        "and saved in it, so that a later run simulates the very same plans",
    )
    args = parser.parse_args()
    if args.clearance is not None:
        _plan_with_clearance(args.clearance)
    families = [f for f in args.families.split(",") if f]
    for family in families:  # an unknown family or cell, or one that does not fit: one line
        try:
            generate(family, 0, args.cell)
        except LlmmapError as e:
            sys.exit(f"error: {e}")
    runs: list[Run] = []
    out = Path(args.out)
    meta = {"python": platform.python_version(), "machine": platform.machine()}
    for seed in range(args.seeds):
        for family in families:
            for planner in (args.planner, args.against):
                if planner is None:
                    continue
                run = run_one(family, seed, planner, args.parallel, args.plans, args.cell)
                runs.append(run)
                on = "" if args.cell == DEFAULT_CELL else f" on {args.cell}"
                print(
                    f"{family}{on} seed {seed} {planner}: "
                    f"sim {'ok' if run.sim_success else 'FAILED'}, "
                    f"{run.arm_arm_contacts} contact ticks, {run.sim_s:.1f} s simulated, "
                    f"{run.wall_s:.1f} s wall, {run.cpu_s:.1f} s CPU"
                    + (f" -- {run.first_failure}" if run.first_failure else ""),
                    flush=True,
                )
                out.write_text(
                    json.dumps({**meta, "runs": [r.model_dump() for r in runs]}, indent=1)
                )
    print()
    print(table([r for r in runs if r.planner == args.planner]))
    if args.against is not None:
        print(f"\n`{args.against}`:\n")
        print(table([r for r in runs if r.planner == args.against]))
        print(f"\nReduction of `{args.planner}` against `{args.against}`:\n")
        print(reduction_table(runs, args.planner, args.against))
    print()
    print(gaps(runs))
    print(f"\nwrote {out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
