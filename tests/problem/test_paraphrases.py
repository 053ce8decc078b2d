"""The paraphrase fixtures' expected goals are sound: well-formed over the scene and reachable.

Two fixtures hold sentences written, by two writers, without reading the built-in reader's
rules, each with the goal it means under issue 10's goal conventions: `paraphrases.jsonl` (the
development set, whose misses the reader was improved on) and `paraphrases_heldout.jsonl` (the
held-out set, never shown to the reader's authors; never tune the reader to it). A wrong
expectation would make the reader's score (benchmarks/reader.py) meaningless, so every goal is
checked here against its scene and planned from the scene's initial state with the default
planner."""

import json
from pathlib import Path

import pytest

from llmmap.domain import bimanual_domain
from llmmap.errors import Unsolvable
from llmmap.execute.ground_truth import ground_truth, validate
from llmmap.formats import read_scene
from llmmap.pddl.check import check_problem
from llmmap.pddl.model import Problem
from llmmap.pddl.parser import parse_goal
from llmmap.pipeline import DEFAULT_PLANNER, custom_task
from llmmap.plan.parallel import DEFAULT_MODE, ParallelRule
from llmmap.plan.planners import get_planner
from llmmap.problem.initial_state import initial_atoms, scene_objects
from llmmap.scene.model import Scene
from llmmap.tasks.model import Task
from llmmap.tasks.registry import FAMILIES, generate

FIXTURES = Path(__file__).parent / "fixtures"
DEVELOPMENT = FIXTURES / "paraphrases.jsonl"
HELD_OUT = FIXTURES / "paraphrases_heldout.jsonl"
KINDS = {"stack", "pour", "serve", "store", "push", "lift", "on", "in", "area", "mixed"}
FIELDS = {"task", "seed", "sentence", "goal", "kind"}
PAPER_FAMILIES = {"servewater", "servefruit", "stackblock-4", "stackblock-5"}


def load_rows(path: Path) -> list[dict]:
    return [json.loads(line) for line in path.read_text().splitlines() if line.strip()]


SETS = {"dev": load_rows(DEVELOPMENT), "heldout": load_rows(HELD_OUT)}
# Sentences about scenes on the dual-nicol and three-arm cells (issue 11), written before the
# reader learnt those cells' hands and areas: {"scene", "sentence", "goal", "kind"}, the scene
# a file fixtures/scenes/NAME.json.
CELLS = FIXTURES / "paraphrases_nhands.jsonl"
CELL_ROWS = load_rows(CELLS)


ROWS = [row for rows in SETS.values() for row in rows]
IDS = [
    f"{name}{i + 1}-{row['task']}-{row['seed']}-{row['kind']}"
    for name, rows in SETS.items()
    for i, row in enumerate(rows)
]


def expected_task(row: dict) -> Task:
    """The generated task with the sentence and its expected goal in place of the answer key."""
    task = generate(row["task"], row["seed"])
    return task.model_copy(update={"instruction": row["sentence"], "goal_pddl": row["goal"]})


@pytest.mark.parametrize("name", SETS)
def test_each_fixture_is_large_and_covers_every_kind(name):
    rows = SETS[name]
    assert len(rows) >= 60
    assert {row["kind"] for row in rows} == KINDS
    assert {row["task"] for row in rows} >= PAPER_FAMILIES
    assert len({row["sentence"] for row in rows}) == len(rows), "a sentence is repeated"


# The families added with robot cells (issue 11) have no held-out paraphrases yet.
CELL_FAMILIES = {f"stackblock-{n}" for n in range(6, 11)} | {"handover-chain", "servefruit-far"}


def test_the_held_out_set_also_covers_the_new_families():
    assert {row["task"] for row in SETS["heldout"]} == set(FAMILIES) - CELL_FAMILIES


@pytest.mark.parametrize("row", ROWS, ids=IDS)
def test_expected_goal_is_well_formed_over_its_scene(row):
    assert set(row) == FIELDS
    assert row["kind"] in KINDS
    goal = parse_goal(row["goal"])
    assert goal, "empty goal"
    assert len(set(goal)) == len(goal), "an atom is repeated"
    # ground_truth checks every atom's predicate, arity, names and types against the scene.
    truth = ground_truth(expected_task(row))
    assert not set(truth.goal) <= truth.init, "the goal already holds: nothing to do"


@pytest.mark.slow
@pytest.mark.parametrize("row", ROWS, ids=IDS)
def test_expected_goal_is_reachable_with_the_default_planner(row):
    task = expected_task(row)
    report = validate(task, plan_for(task))
    assert report.success, f"{row['sentence']!r}: {report.failure}"


def plan_for(task: Task):
    """The default planner's plan from the scene's initial state to the task's goal."""
    domain = bimanual_domain()
    problem = Problem(
        name="paraphrase",
        domain_name=domain.name,
        objects=scene_objects(task.scene),
        init=initial_atoms(task.scene),
        goal=parse_goal(task.goal_pddl),
    )
    check_problem(domain, problem)
    rule = ParallelRule.from_scene(task.scene, DEFAULT_MODE)
    return get_planner(DEFAULT_PLANNER).solve(domain, problem, 60, rule)


def cell_scene(row: dict) -> Scene:
    return read_scene(FIXTURES / "scenes" / f"{row['scene']}.json")


def cell_task(row: dict) -> Task:
    return custom_task(cell_scene(row), row["sentence"], parse_goal(row["goal"]))


def test_the_cell_sentences_cover_both_cells_and_are_not_repeated():
    assert {row["scene"] for row in CELL_ROWS} == {"dual_nicol", "three_arm"}
    assert {cell_scene(row).robot_cell.name for row in CELL_ROWS} == {"dual-nicol", "three-arm"}
    assert len({(row["scene"], row["sentence"]) for row in CELL_ROWS}) == len(CELL_ROWS)
    assert all(row["kind"] in KINDS for row in CELL_ROWS)


@pytest.mark.parametrize("row", CELL_ROWS, ids=[r["sentence"][:40] for r in CELL_ROWS])
def test_expected_cell_goal_is_well_formed_over_its_scene(row):
    assert set(row) == {"scene", "sentence", "goal", "kind"}
    truth = ground_truth(cell_task(row))  # names and types against the scene and its cell
    assert not set(truth.goal) <= truth.init, "the goal already holds: nothing to do"


# Two hands on a thing that is not bulky: read by the conventions, but no skill lifts a small
# thing with two hands, on any cell (NICOL refuses it the same way, exit 3).
TWO_HANDS_ON_A_SMALL_THING = {
    "Hold the green block with both hands.",
    "Lift the blue block with both hands.",
}


@pytest.mark.slow
@pytest.mark.parametrize("row", CELL_ROWS, ids=[r["sentence"][:40] for r in CELL_ROWS])
def test_expected_cell_goal_is_reachable_with_the_default_planner(row):
    task = cell_task(row)
    if row["sentence"] in TWO_HANDS_ON_A_SMALL_THING:
        with pytest.raises(Unsolvable):
            plan_for(task)
        return
    report = validate(task, plan_for(task))
    assert report.success, f"{row['sentence']!r}: {report.failure}"
