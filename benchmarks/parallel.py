"""The cost of safe parallel steps: the optimal planner under `--parallel safe` and `free`.

    python benchmarks/parallel.py                        # 4 families x seeds 0-19, both modes
    python benchmarks/parallel.py --families stackblock-5 --seeds 5 --out parallel.json

Each instance is planned under `free` and then under `safe`, one right after the other, so
their times compare.  Every plan is executed against the true task under the rule it was made
for, and every `free` plan also under `safe` (how many of the paper's plans would cross the
arms).  Planner time is CPU time (this process and its planner children, which is where the
optimal planner runs), so that other load on the machine does not count.  Prints a Markdown
table and writes every measurement as JSON.
"""

from __future__ import annotations

import argparse
import json
import platform
import resource
import statistics
import sys
from pathlib import Path

from pydantic import BaseModel

from llmmap.domain import bimanual_domain
from llmmap.errors import LlmmapError
from llmmap.execute.ground_truth import validate
from llmmap.pipeline import problem_name
from llmmap.plan.parallel import PARALLEL_MODES, ParallelRule
from llmmap.plan.planners import get_planner
from llmmap.problem.writer import get_writer
from llmmap.tasks.model import Task
from llmmap.tasks.registry import FAMILIES, generate


class Run(BaseModel):
    family: str
    seed: int
    mode: str
    ok: bool
    error: str | None = None
    cpu_s: float
    makespan: int | None = None
    actions: int | None = None
    optimal: bool = False
    actions_minimal: bool = False
    safe_ok: bool = False  # the plan passes the executor under safe


def cpu_seconds() -> float:
    """CPU time of this process and of its reaped children (the planner runs in one)."""
    own = resource.getrusage(resource.RUSAGE_SELF)
    kids = resource.getrusage(resource.RUSAGE_CHILDREN)
    return own.ru_utime + own.ru_stime + kids.ru_utime + kids.ru_stime


def measure(task: Task, planner: str, mode: str, timeout: float) -> Run:
    domain = bimanual_domain()
    problem = get_writer("builtin").write(task.scene, task.instruction, problem_name(task))
    rule = ParallelRule.from_scene(task.scene, mode)
    base = {"family": task.family, "seed": task.seed, "mode": mode}
    start = cpu_seconds()
    try:
        plan = get_planner(planner).solve(domain, problem, timeout, rule)
    except LlmmapError as e:
        return Run(**base, ok=False, error=f"{type(e).__name__}: {e}", cpu_s=cpu_seconds() - start)
    cpu = cpu_seconds() - start
    report = validate(task, plan, mode)
    return Run(
        **base,
        ok=report.success and plan.stats.parallel == mode,
        error=None if report.success else str(report.failure),
        cpu_s=cpu,
        makespan=plan.makespan,
        actions=len(plan.actions),
        optimal=plan.stats.makespan_optimal,
        actions_minimal=plan.stats.actions_minimal,
        safe_ok=validate(task, plan, "safe").success,
    )


def table(runs: list[Run], families: list[str]) -> tuple[str, dict]:
    lines = [
        "| family | solved free / safe | makespan mean free | safe | mean extra steps "
        "| instances changed | actions mean free | safe | proven minimal free / safe "
        "| free plans that cross the arms | CPU s median free | safe | CPU ratio safe/free "
        "(median of per-instance) |",
        "|---|---|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    figures: dict[str, dict] = {}
    for family in families:
        free = {r.seed: r for r in runs if r.family == family and r.mode == "free"}
        safe = {r.seed: r for r in runs if r.family == family and r.mode == "safe"}
        both = [(free[s], safe[s]) for s in sorted(free) if s in safe and free[s].ok and safe[s].ok]
        if not both:
            continue
        extra = [b.makespan - a.makespan for a, b in both]
        ratios = [b.cpu_s / a.cpu_s for a, b in both if a.cpu_s > 0]
        row = {
            "solved_free": sum(r.ok for r in free.values()),
            "solved_safe": sum(r.ok for r in safe.values()),
            "instances": len(free),
            "makespan_free": statistics.mean(a.makespan for a, _ in both),
            "makespan_safe": statistics.mean(b.makespan for _, b in both),
            "extra_steps": statistics.mean(extra),
            "changed": sum(x != 0 for x in extra),
            "actions_free": statistics.mean(a.actions for a, _ in both),
            "actions_safe": statistics.mean(b.actions for _, b in both),
            "optimal_free": sum(a.optimal for a, _ in both),
            "optimal_safe": sum(b.optimal for _, b in both),
            "free_crossing": sum(not a.safe_ok for a, _ in both),
            "cpu_free": statistics.median(a.cpu_s for a, _ in both),
            "cpu_safe": statistics.median(b.cpu_s for _, b in both),
            "cpu_ratio": statistics.median(ratios) if ratios else None,
        }
        figures[family] = row
        ratio = f"{row['cpu_ratio']:.2f}x" if row["cpu_ratio"] is not None else "–"
        lines.append(
            f"| {family} | {row['solved_free']}/{row['instances']} / "
            f"{row['solved_safe']}/{row['instances']} | {row['makespan_free']:.2f} | "
            f"{row['makespan_safe']:.2f} | {row['extra_steps']:.2f} | "
            f"{row['changed']}/{len(both)} | {row['actions_free']:.2f} | "
            f"{row['actions_safe']:.2f} | {row['optimal_free']}/{len(both)} / "
            f"{row['optimal_safe']}/{len(both)} | {row['free_crossing']}/{len(both)} | "
            f"{row['cpu_free']:.3f} | {row['cpu_safe']:.3f} | {ratio} |"
        )
    return "\n".join(lines), figures


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--families", default=",".join(FAMILIES))
    parser.add_argument("--seeds", type=int, default=20)
    parser.add_argument("--planner", default="optimal")
    parser.add_argument("--timeout", type=float, default=60.0)
    parser.add_argument("--out", default="bench-parallel.json")
    args = parser.parse_args()
    families = args.families.split(",")
    machine = f"{platform.machine()}, {platform.python_version()}"
    runs: list[Run] = []
    for family in families:
        for seed in range(args.seeds):
            task = generate(family, seed)
            for mode in ("free", "safe"):
                runs.append(measure(task, args.planner, mode, args.timeout))
                r = runs[-1]
                save(args.out, machine, args, runs, {})
                print(
                    f"{family} {seed} {mode}: ok={r.ok} makespan={r.makespan} "
                    f"actions={r.actions} cpu_s={r.cpu_s:.3f}",
                    file=sys.stderr,
                    flush=True,
                )
    text, figures = table(runs, families)
    print(
        f"## {args.planner} under --parallel free and safe (seeds 0–{args.seeds - 1}, "
        f"{machine}, timeout {args.timeout:g} s)\n"
    )
    print(text)
    save(args.out, machine, args, runs, figures)
    print(f"\nwrote {args.out}", file=sys.stderr)
    return 0


def save(out: str, machine: str, args, runs: list[Run], figures: dict) -> None:
    """Write every measurement so far: a long run that stops early keeps what it measured."""
    data = {
        "machine": machine,
        "planner": args.planner,
        "modes": list(PARALLEL_MODES),
        "figures": figures,
        "runs": [r.model_dump() for r in runs],
    }
    tmp = Path(out + ".tmp")
    tmp.write_text(json.dumps(data, indent=1))
    tmp.replace(out)


if __name__ == "__main__":
    sys.exit(main())
