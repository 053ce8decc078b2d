"""The built-in reader on every generator phrasing: the share read into exactly the task's goal.

    python benchmarks/phrasings.py                 # every family, seeds 0-99
    python benchmarks/phrasings.py --seeds 20 --json phrasings.json
    python benchmarks/phrasings.py --cell dual-nicol     # the families laid out on any cell

For each family and seed, the generated instruction is read against the generated scene and
the goal compared, as a set of atoms, with the task's answer key (goal_pddl).  Prints a
Markdown table and writes the figures as JSON; a miss is listed with its instruction.
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

from pydantic import BaseModel

from llmmap.errors import LlmmapError
from llmmap.pddl.parser import parse_goal
from llmmap.problem.reader import translate_goal
from llmmap.tasks.registry import DEFAULT_CELL, FAMILIES, generate


class FamilyFigure(BaseModel):
    family: str
    phrasings: int  # instructions read (one per seed)
    distinct: int  # different instruction texts among them
    read: int  # read into exactly the answer key's goal
    cpu_ms_mean: float
    misses: list[str]

    @property
    def percent(self) -> float:
        return 100.0 * self.read / self.phrasings


def measure(family: str, seeds: int, cell: str = DEFAULT_CELL) -> FamilyFigure:
    read, misses, texts, cpu_s = 0, [], set(), 0.0
    for seed in range(seeds):
        task = generate(family, seed, cell)
        texts.add(task.instruction)
        start = time.process_time()
        try:
            got = translate_goal(task.scene, task.instruction)
        except LlmmapError as e:
            got, why = None, str(e)
        else:
            why = "a different goal"
        cpu_s += time.process_time() - start
        ok = got is not None and sorted(got) == sorted(parse_goal(task.goal_pddl))
        read += ok
        if not ok:
            misses.append(f"seed {seed}: {task.instruction!r}: {why}")
    cpu_ms = 1000 * cpu_s / seeds
    return FamilyFigure(
        family=family,
        phrasings=seeds,
        distinct=len(texts),
        read=read,
        cpu_ms_mean=round(cpu_ms, 2),
        misses=misses,
    )


def on_cell(cell: str) -> list[str]:
    """The families a cell's tasks are generated for: all on NICOL, else those of any cell."""
    if cell == DEFAULT_CELL:
        return list(FAMILIES)
    return [name for name, spec in FAMILIES.items() if spec.any_cell]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, default=100, help="seeds 0..N-1 (default 100)")
    parser.add_argument("--families", help="default: every family laid out on the cell")
    parser.add_argument("--cell", default=DEFAULT_CELL, help=f"a shipped cell ({DEFAULT_CELL})")
    parser.add_argument("--json", type=Path, default=None, help="write the figures here")
    args = parser.parse_args()
    families = args.families.split(",") if args.families else on_cell(args.cell)
    figures = [measure(f, args.seeds, args.cell) for f in families]
    on = "" if args.cell == DEFAULT_CELL else f" on {args.cell}"
    print(f"#### Built-in reader on the generators' phrasings{on} (seeds 0-{args.seeds - 1})\n")
    print("| family | phrasings | distinct texts | read exactly | % | reading CPU ms |")
    print("|---|---|---|---|---|---|")
    for f in figures:
        print(
            f"| {f.family} | {f.phrasings} | {f.distinct} | {f.read} | {f.percent:.1f} | "
            f"{f.cpu_ms_mean:.2f} |"
        )
    total = sum(f.read for f in figures), sum(f.phrasings for f in figures)
    print(f"\nall families: {total[0]}/{total[1]} read exactly")
    for f in figures:
        for miss in f.misses:
            print(f"- {f.family} {miss}")
    if args.json:
        args.json.write_text(json.dumps([f.model_dump() for f in figures], indent=2) + "\n")


if __name__ == "__main__":
    main()
