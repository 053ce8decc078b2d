"""The paraphrase fixture's expected goals are sound: well-formed over the scene and reachable.

The fixture holds sentences written without reading the built-in reader's rules, each with the
goal it means under issue 10's goal conventions. A wrong expectation would make the reader's
score (benchmarks/reader.py) meaningless, so every goal is checked here against its scene and
planned from the scene's initial state with the default planner."""

import json
from pathlib import Path

import pytest

from llmmap.domain import bimanual_domain
from llmmap.execute.ground_truth import ground_truth, validate
from llmmap.pddl.check import check_problem
from llmmap.pddl.model import Problem
from llmmap.pddl.parser import parse_goal
from llmmap.pipeline import DEFAULT_PLANNER
from llmmap.plan.planners import get_planner
from llmmap.problem.initial_state import initial_atoms, scene_objects
from llmmap.tasks.model import Task
from llmmap.tasks.registry import generate

FIXTURE = Path(__file__).parent / "fixtures" / "paraphrases.jsonl"
KINDS = {"stack", "pour", "serve", "store", "push", "lift", "on", "in", "area", "mixed"}
FIELDS = {"task", "seed", "sentence", "goal", "kind"}
ROWS = [json.loads(line) for line in FIXTURE.read_text().splitlines() if line.strip()]
IDS = [f"{i + 1}-{row['task']}-{row['seed']}-{row['kind']}" for i, row in enumerate(ROWS)]


def expected_task(row: dict) -> Task:
    """The generated task with the sentence and its expected goal in place of the answer key."""
    task = generate(row["task"], row["seed"])
    return task.model_copy(update={"instruction": row["sentence"], "goal_pddl": row["goal"]})


def test_the_fixture_is_large_and_covers_every_kind():
    assert len(ROWS) >= 60
    assert {row["kind"] for row in ROWS} == KINDS
    assert {row["task"] for row in ROWS} == {
        "servewater",
        "servefruit",
        "stackblock-4",
        "stackblock-5",
    }
    assert len({row["sentence"] for row in ROWS}) == len(ROWS), "a sentence is repeated"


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
    domain = bimanual_domain()
    problem = Problem(
        name="paraphrase",
        domain_name=domain.name,
        objects=scene_objects(task.scene),
        init=initial_atoms(task.scene),
        goal=parse_goal(row["goal"]),
    )
    check_problem(domain, problem)
    plan = get_planner(DEFAULT_PLANNER).solve(domain, problem, 60)
    report = validate(task, plan)
    assert report.success, f"{row['sentence']!r}: {report.failure}"
