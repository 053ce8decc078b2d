"""Whole `llmmap plan --scene FILE --instruction TEXT` processes on the paper's families.

    python benchmarks/plan_scene.py                 # 4 families x seeds 0-4
    python benchmarks/plan_scene.py --seeds 20 --out plan_scene.json

Each instance's scene is written as a scene file (no answer key) and its generator's
instruction is passed as words, as a user would type them; the process is timed from start
to exit, Python start-up included.  Wall time and CPU time (the process and every child it
waited for: user + system) are both reported: on a busy machine CPU time is the fairer
figure.  Prints a Markdown table and writes every run as JSON.
"""

from __future__ import annotations

import argparse
import json
import platform
import resource
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from planners import PAPER_FAMILIES, quantile

from llmmap.formats import write_json_model
from llmmap.scene.model import SceneFile
from llmmap.tasks.registry import generate


def children_cpu_s() -> float:
    usage = resource.getrusage(resource.RUSAGE_CHILDREN)
    return usage.ru_utime + usage.ru_stime


def run_once(scene: Path, instruction: str) -> dict[str, float | int]:
    cpu, start = children_cpu_s(), time.perf_counter()
    done = subprocess.run(
        [sys.executable, "-m", "llmmap.cli", "plan", "--scene", str(scene)]
        + ["--instruction", instruction],
        capture_output=True,
        check=False,
        timeout=300,
    )
    return {
        "wall_s": time.perf_counter() - start,
        "cpu_s": children_cpu_s() - cpu,
        "exit": done.returncode,
    }


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, default=5, help="seeds per family (default 5)")
    parser.add_argument("--families", default=",".join(PAPER_FAMILIES))
    parser.add_argument("--out", default="plan_scene.json", help="JSON file to write")
    args = parser.parse_args()
    runs = []
    with tempfile.TemporaryDirectory() as tmp:
        for family in args.families.split(","):
            for seed in range(args.seeds):
                task = generate(family, seed)
                scene = Path(tmp) / f"{family}_{seed}.json"
                write_json_model(scene, SceneFile.of(task.scene))
                runs.append({"family": family, "seed": seed, **run_once(scene, task.instruction)})
    print(table(runs, args.families.split(",")))
    machine = f"{platform.machine()}, Python {platform.python_version()}"
    Path(args.out).write_text(json.dumps({"machine": machine, "runs": runs}, indent=1))
    print(f"\nwrote {args.out}", file=sys.stderr)
    return 0 if all(r["exit"] == 0 for r in runs) else 1


def table(runs: list[dict], families: list[str]) -> str:
    rows = [
        "| family | runs | exit 0 | CPU s median | CPU s p90 | wall s median | wall s p90 |",
        "|---|---|---|---|---|---|---|",
    ]
    for family in [*families, "all"]:
        mine = [r for r in runs if family in ("all", r["family"])]
        cpu, wall = [r["cpu_s"] for r in mine], [r["wall_s"] for r in mine]
        ok = sum(r["exit"] == 0 for r in mine)
        rows.append(
            f"| {family} | {len(mine)} | {ok} | {statistics.median(cpu):.2f} | "
            f"{quantile(cpu, 0.9):.2f} | {statistics.median(wall):.2f} | "
            f"{quantile(wall, 0.9):.2f} |"
        )
    return "\n".join(rows)


if __name__ == "__main__":
    sys.exit(main())
