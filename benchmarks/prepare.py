"""CPU time the optimal planner spends outside clingo's search, and whole `llmmap plan` processes,
for one or two source trees side by side (issue #12).

    python benchmarks/prepare.py                              # this checkout
    python benchmarks/prepare.py --trees /path/to/main,.      # paired: main against this one
    python benchmarks/prepare.py --seeds 10 --process-seeds 0 --out prepare.json

Each instance is measured in a fresh Python process, as the planner's child is: `prepare()`
(grounding, fact groups, h^2, relaxed layers, landmarks), then `StepSolver` (`encode()`, and
clingo reading the facts and grounding the base program), CPU seconds of each.  With two trees
the runs alternate per instance, so load on a shared machine falls on both alike; the ratio is
the median of per-instance ratios (second tree over first).  `--process-seeds` also times whole
`llmmap plan --task stackblock-5` processes (CPU of the process and its children, bytecode
cached in a temporary folder per tree, as an installed package's is).  Prints Markdown, writes
JSON.
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path

from pydantic import BaseModel

# (family, cell, step rule): StackBlock-5 on the paper's cell, and 8 blocks in 2 piles on the
# four-hand cell (issue #11).
CASES = (("stackblock-5", "nicol", "safe"), ("stackblock-8x2", "dual-nicol", "free"))


class StageTimes(BaseModel):
    tree: str
    family: str
    cell: str
    parallel: str
    seed: int
    prepare_s: float
    solver_s: float


class ProcessTime(BaseModel):
    tree: str
    seed: int
    cpu_s: float


def worker(family: str, cell: str, seed: int, parallel: str) -> None:
    """Print the CPU seconds of prepare() and of StepSolver() for one instance."""
    import gc
    import time

    from llmmap.domain import bimanual_domain
    from llmmap.pddl.parser import parse_goal
    from llmmap.pipeline import problem_name
    from llmmap.plan.optimal import OptimalPlanner, StepSolver, prepare
    from llmmap.plan.parallel import ParallelRule
    from llmmap.problem.writer import scene_problem
    from llmmap.tasks.registry import generate

    task = generate(family, seed, cell)
    goal = parse_goal(task.goal_pddl)
    problem = scene_problem(task.scene, goal, problem_name(task), "answer key")
    rule = ParallelRule.from_scene(task.scene, parallel)
    domain = bimanual_domain()
    gc.freeze()  # as the planner's child does
    start = time.process_time()
    prepared = prepare(domain, problem)
    prepared_at = time.process_time()
    # Its control loads in a thread: wait for it, so the figure holds reading the program.
    StepSolver(prepared, False, OptimalPlanner().options, rule).ctl  # noqa: B018
    print(prepared_at - start, time.process_time() - prepared_at)


def _env(tree: str, cache: str) -> dict[str, str]:
    env = dict(os.environ, PYTHONPATH=str(Path(tree).resolve()), PYTHONPYCACHEPREFIX=cache)
    env.pop("PYTHONDONTWRITEBYTECODE", None)
    return env


def _children_cpu() -> float:
    r = resource.getrusage(resource.RUSAGE_CHILDREN)
    return r.ru_utime + r.ru_stime


def stage_times(tree: str, cache: str, family: str, cell: str, parallel: str, seed: int):
    command = [sys.executable, __file__, "--worker", family, cell, str(seed), parallel]
    out = subprocess.run(
        command, env=_env(tree, cache), capture_output=True, text=True, check=True, timeout=600
    ).stdout.split()
    return StageTimes(
        tree=tree,
        family=family,
        cell=cell,
        parallel=parallel,
        seed=seed,
        prepare_s=float(out[0]),
        solver_s=float(out[1]),
    )


def process_time(tree: str, cache: str, seed: int) -> ProcessTime:
    before = _children_cpu()
    subprocess.run(
        [sys.executable, "-m", "llmmap.cli", "plan", "--task", "stackblock-5", "--seed", str(seed)],
        env=_env(tree, cache),
        capture_output=True,
        check=False,
        timeout=300,
    )
    return ProcessTime(tree=tree, seed=seed, cpu_s=_children_cpu() - before)


def _ratio(rows: list, trees: list[str], value) -> str:
    """The median of per-instance ratios, second tree over first."""
    if len(trees) < 2:
        return ""
    ratios = [value(b) / value(a) for a, b in zip(rows[0::2], rows[1::2], strict=True)]
    return f"{statistics.median(ratios):.3f}x"


def main() -> int:
    if len(sys.argv) > 1 and sys.argv[1] == "--worker":
        family, cell, seed, parallel = sys.argv[2:6]
        worker(family, cell, int(seed), parallel)
        return 0
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--trees", default=".", help="one or two source trees, comma-separated")
    parser.add_argument("--seeds", type=int, default=10, help="seeds 0..N-1 of each case")
    parser.add_argument("--process-seeds", type=int, default=10, help="0 to skip")
    parser.add_argument("--out", default="prepare.json")
    args = parser.parse_args()
    trees = args.trees.split(",")
    if not 1 <= len(trees) <= 2:
        parser.error("--trees takes one or two source trees")
    stages: list[StageTimes] = []
    processes: list[ProcessTime] = []
    with tempfile.TemporaryDirectory(prefix="llmmap-pycache-") as folder:
        caches = [os.path.join(folder, str(i)) for i in range(len(trees))]
        for tree, cache in zip(trees, caches, strict=True):  # fill each bytecode cache
            stage_times(tree, cache, *CASES[0], 0)
        print("| tree | family | cell | parallel | prepare() ms median | StepSolver() ms median |")
        print("|---|---|---|---|---|---|")
        for family, cell, parallel in CASES:
            rows = []
            for seed in range(args.seeds):
                pairs = list(zip(trees, caches, strict=True))
                for tree, cache in pairs if seed % 2 == 0 else pairs[::-1]:
                    rows.append(stage_times(tree, cache, family, cell, parallel, seed))
            rows.sort(key=lambda r: (r.seed, trees.index(r.tree)))
            stages += rows
            for tree in trees:
                mine = [r for r in rows if r.tree == tree]
                prep = statistics.median(r.prepare_s for r in mine) * 1000
                solver = statistics.median(r.solver_s for r in mine) * 1000
                print(f"| {tree} | {family} | {cell} | {parallel} | {prep:.1f} | {solver:.1f} |")
            if len(trees) == 2:
                print(
                    f"| ratio | {family} | {cell} | {parallel} | "
                    f"{_ratio(rows, trees, lambda r: r.prepare_s)} | "
                    f"{_ratio(rows, trees, lambda r: r.solver_s)} |"
                )
        for seed in range(args.process_seeds):
            pairs = list(zip(trees, caches, strict=True))
            for tree, cache in pairs if seed % 2 == 0 else pairs[::-1]:
                processes.append(process_time(tree, cache, seed))
    if processes:
        processes.sort(key=lambda p: (p.seed, trees.index(p.tree)))
        print()
        for tree in trees:
            cpu = statistics.median(p.cpu_s for p in processes if p.tree == tree)
            print(f"Whole `llmmap plan --task stackblock-5`, {tree}: CPU median {cpu:.3f} s")
        if len(trees) == 2:
            print(f"ratio {_ratio(processes, trees, lambda p: p.cpu_s)}")
    data = {
        "trees": trees,
        "stages": [r.model_dump() for r in stages],
        "processes": [p.model_dump() for p in processes],
    }
    Path(args.out).write_text(json.dumps(data, indent=1))
    print(f"\nwrote {args.out}", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
