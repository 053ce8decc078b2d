"""Reader benchmark: how many independently written sentences the built-in reader reads right.

    python benchmarks/reader.py                                   # the paraphrase fixture
    python benchmarks/reader.py --json reader.json                # also write every result
    python benchmarks/reader.py --file my_sentences.jsonl --quiet

Each line of the file is {"task", "seed", "sentence", "goal", "kind"}: a sentence about the
scene of a generated task and the goal it means (issue 10's goal conventions); or
{"scene", "sentence", "goal", "kind"}, where "scene" names a scene file `scenes/NAME.json`
beside the sentences file (a scene on another robot cell, issue 11). A sentence is
read when the reader's goal has exactly the expected atoms, as a set. Prints the score, the
score by kind, and every miss with the reader's error or the goal it wrote instead.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from collections import defaultdict
from pathlib import Path

from pydantic import ValidationError

from llmmap.errors import InputError, LlmmapError
from llmmap.formats import read_scene
from llmmap.pddl.model import Atom
from llmmap.pddl.parser import parse_goal
from llmmap.problem.translator import translate_goal
from llmmap.scene.model import Frozen, Scene
from llmmap.tasks.registry import generate

DEFAULT_FILE = Path(__file__).parent.parent / "tests/problem/fixtures/paraphrases.jsonl"


class Paraphrase(Frozen):
    task: str | None = None
    seed: int | None = None
    scene: str | None = None  # a scene file scenes/NAME.json beside the sentences, not a task
    sentence: str
    goal: str
    kind: str


class Reading(Frozen):
    """What the reader made of one sentence."""

    paraphrase: Paraphrase
    read: bool
    error: str | None = None  # the reader refused the sentence
    goal: str | None = None  # the goal it wrote, when it wrote one
    missing: tuple[str, ...] = ()  # expected atoms it left out
    extra: tuple[str, ...] = ()  # atoms it added that were not expected
    reader_s: float


def load(path: Path) -> list[tuple[Paraphrase, Scene]]:
    """Read the JSON Lines file and each sentence's scene; a bad line is an error naming it."""
    rows = []
    for number, line in enumerate(path.read_text().splitlines(), 1):
        if not line.strip():
            continue
        try:
            row = Paraphrase.model_validate_json(line)
        except ValidationError as e:
            msg = e.errors()[0]["msg"]
            raise InputError(f"line {number}: not a paraphrase record: {msg}") from None
        rows.append((row, scene_of(row, path.parent, number)))
    return rows


def scene_of(row: Paraphrase, folder: Path, number: int) -> Scene:
    if row.scene is not None:
        return read_scene(folder / "scenes" / f"{row.scene}.json")
    if row.task is None or row.seed is None:
        raise InputError(f"line {number}: a paraphrase needs a task and a seed, or a scene")
    return generate(row.task, row.seed).scene


def where(row: Paraphrase) -> str:
    return f"scene {row.scene}" if row.scene is not None else f"{row.task} seed {row.seed}"


def goal_text(atoms: set[Atom]) -> str:
    return "(and " + " ".join(sorted(str(a) for a in atoms)) + ")"


def read_one(paraphrase: Paraphrase, scene: Scene) -> Reading:
    expected = set(parse_goal(paraphrase.goal))
    start = time.process_time()
    try:
        got = set(translate_goal(scene, paraphrase.sentence))
    except Exception as e:  # a crash of a reader under development is a miss, not the end
        elapsed = time.process_time() - start
        what = "" if isinstance(e, LlmmapError) else "crashed: "
        return Reading(
            paraphrase=paraphrase,
            read=False,
            error=f"{what}{type(e).__name__}: {e}",
            reader_s=elapsed,
        )
    return Reading(
        paraphrase=paraphrase,
        read=got == expected,
        goal=goal_text(got),
        missing=tuple(sorted(str(a) for a in expected - got)),
        extra=tuple(sorted(str(a) for a in got - expected)),
        reader_s=time.process_time() - start,
    )


def percent(hits: int, total: int) -> str:
    return f"{hits}/{total} ({100 * hits / total:.1f} %)" if total else "0/0"


def print_report(readings: list[Reading], quiet: bool) -> None:
    hits = sum(r.read for r in readings)
    print(f"reader: {percent(hits, len(readings))} sentences read to the expected goal\n")
    by_kind: dict[str, list[Reading]] = defaultdict(list)
    for r in readings:
        by_kind[r.paraphrase.kind].append(r)
    print("| kind | read |\n|---|---|")
    for kind in sorted(by_kind):
        group = by_kind[kind]
        print(f"| {kind} | {percent(sum(r.read for r in group), len(group))} |")
    cpu = sum(r.reader_s for r in readings)
    print(f"\nreader CPU time: {cpu:.3f} s in all, {1000 * cpu / len(readings):.2f} ms a sentence")
    if quiet:
        return
    misses = [r for r in readings if not r.read]
    if misses:
        print(f"\n## {len(misses)} misses\n")
    for r in misses:
        p = r.paraphrase
        print(f"- [{p.kind}] {where(p)}: {p.sentence!r}")
        if r.error is not None:
            print(f"    refused: {r.error.splitlines()[0]}")
            continue
        print(f"    read as: {r.goal}")
        if r.missing:
            print(f"    missing: {' '.join(r.missing)}")
        if r.extra:
            print(f"    extra:   {' '.join(r.extra)}")


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--file", type=Path, default=DEFAULT_FILE, help="sentences (JSON Lines)")
    parser.add_argument("--json", type=Path, metavar="OUT", help="write every result as JSON")
    parser.add_argument("--quiet", action="store_true", help="print the scores, not the misses")
    args = parser.parse_args(argv)
    if not args.file.is_file():
        print(f"no such file: {args.file}", file=sys.stderr)
        return 2
    try:
        readings = [read_one(p, scene) for p, scene in load(args.file)]
    except LlmmapError as e:  # a bad line, an unknown family, a goal that does not parse
        print(f"{args.file}: {e}", file=sys.stderr)
        return 2
    if not readings:
        print(f"no sentences in {args.file}", file=sys.stderr)
        return 2
    print_report(readings, args.quiet)
    if args.json:
        summary = {
            "file": str(args.file),
            "read": sum(r.read for r in readings),
            "total": len(readings),
            "results": [r.model_dump(mode="json") for r in readings],
        }
        args.json.write_text(json.dumps(summary, indent=1) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
