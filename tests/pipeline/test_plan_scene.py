"""plan_scene: a scene and words in, a plan checked against the goal as read; no answer key."""

from pathlib import Path

import pytest

from llmmap.errors import InputError
from llmmap.execute.ground_truth import validate
from llmmap.formats import read_scene
from llmmap.llm.registry import LlmOptions
from llmmap.pddl.parser import parse_goal
from llmmap.pipeline import custom_task, plan_scene, plan_task
from llmmap.problem.llm_writer import WriterMode
from llmmap.scene.model import (
    Cell,
    CellArea,
    CellHand,
    CellLine,
    Human,
    PointKind,
    Position,
    Scene,
    SceneObject,
    ScenePoint,
)
from llmmap.tasks.model import Task
from llmmap.tasks.registry import generate
from tests.llm.fake_server import chat, fake_server

EXAMPLE = Path(__file__).parents[2] / "examples" / "scene.json"


@pytest.mark.parametrize(("family", "seed"), [("servewater", 5), ("stackblock-4", 2)])
def test_a_generated_scene_and_its_words_plan_like_the_task(family, seed):
    task = generate(family, seed)
    run = plan_scene(task.scene, task.instruction)
    assert run.report.success and run.family == "custom"
    assert set(parse_goal(run.goal_pddl)) == set(parse_goal(task.goal_pddl))
    # The same problem gets the same proven makespan; which of several equally short plans
    # comes back may differ, since the fewest-actions search is budgeted in wall time.
    as_task = plan_task(task).plan
    assert run.plan.stats.makespan_optimal and as_task.stats.makespan_optimal
    assert run.plan.makespan == as_task.makespan
    # The plan also reaches the answer key the scene was generated with.
    assert validate(task, run.plan).success


def test_the_example_scene_plans_a_given_goal():
    scene = read_scene(EXAMPLE)
    goal = "(and (on red_block yellow_block) (is_free red_block) (has_water green_cup))"
    run = plan_scene(scene, goal=goal)
    assert run.writer == "goal" and run.report.success
    assert run.plan.stats.makespan_optimal
    assert "(on red_block yellow_block)" in run.problem_pddl


def test_a_given_goal_skips_the_writer_even_with_words_it_cannot_read():
    scene = read_scene(EXAMPLE)
    run = plan_scene(scene, "mach den Becher voll", goal="(and (has_water green_cup))")
    assert run.report.success and run.writer == "goal"


def test_an_llm_writer_gets_the_scene_and_words_and_its_goal_is_what_is_executed(monkeypatch):
    pytest.importorskip("openai")
    monkeypatch.setenv("OPENAI_API_KEY", "sk-test")
    scene = read_scene(EXAMPLE)
    with fake_server(chat("(and (lifting blue_cup right))")) as server:
        run = plan_scene(
            scene,
            "pick up the blue cup",
            llm="openai:fake-model",
            llm_options=LlmOptions(base_url=server.url),
            llm_mode=WriterMode.GOAL,
        )
        prompt = server.requests[0]["body"]["messages"][-1]["content"]
    assert run.report.success and run.goal_pddl == "(lifting blue_cup right)"
    assert "Instruction: pick up the blue cup" in prompt
    assert "the blue cup (la tasse bleue)" in prompt  # the scene's labels reach the model
    assert "The robot has two hands, left and right" in prompt


def test_a_plan_that_misses_the_goal_as_read_fails_the_check():
    scene = read_scene(EXAMPLE)
    run = plan_scene(scene, goal="(and (has_water green_cup))")
    other = custom_task(scene, "", parse_goal("(and (on red_block yellow_block))"))
    assert not validate(other, run.plan).success


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"instruction": ""}, "the instruction is empty"),
        ({"instruction": "x" * 2001}, "at most 2000"),
        ({"instruction": "fill\x07 it"}, "control character"),
        ({"goal": "(has_water teapot)"}, "the scene has: blue_cup, green_cup"),
    ],
)
def test_bad_input_is_refused_before_any_writing_or_planning(kwargs, message):
    with pytest.raises(InputError, match=message):
        plan_scene(read_scene(EXAMPLE), **kwargs)


def wide_cell() -> Cell:
    """Two hands, four strips; only the middle two are shared."""
    strips = ("far_left", "mid_left", "mid_right", "far_right")
    return Cell(
        name="wide",
        areas=tuple(CellArea(name=n, label=f"the {n.replace('_', ' ')}") for n in strips),
        lines=(
            CellLine(name="a", y=0.3, u=260),
            CellLine(name="b", y=0.0, u=320),
            CellLine(name="c", y=-0.3, u=380),
        ),
        hands=(
            CellHand(
                name="left", mount=Position(x=0.3, y=0.5), home="far_left", reaches=strips[:3]
            ),
            CellHand(
                name="right", mount=Position(x=0.3, y=-0.5), home="far_right", reaches=strips[1:]
            ),
        ),
    )


def test_a_scene_with_its_own_cell_plans_a_handover_through_the_shared_strips():
    scene = Scene(
        objects=(
            SceneObject(
                name="red_block", kind="block", color="red", position=Position(x=0.5, y=0.5)
            ),
        ),
        points=(
            ScenePoint(
                name="drop",
                kind=PointKind.STORE,
                label="the drop point on the far right",
                position=Position(x=0.5, y=-0.5),
            ),
            ScenePoint(
                name="handover_1",
                kind=PointKind.HANDOVER,
                label="the handover point",
                position=Position(x=0.56, y=0.1),
            ),
        ),
        human=Human(position=Position(x=1.25, y=0.0)),
        cell=wide_cell(),
    )
    run = plan_scene(scene, goal="(and (object_at_point red_block drop) (is_free red_block))")
    assert run.report.success
    hands = [a.hands for a in run.plan.actions]
    assert ("left",) in hands and ("right",) in hands  # one hand cannot reach both ends
    assert "(arm_access left mid_right)" in run.problem_pddl


def test_a_custom_task_file_needs_no_target_but_a_family_task_does():
    task = generate("servefruit", 0)
    custom = Task(family="custom", scene=task.scene, instruction="x", goal_pddl=task.goal_pddl)
    assert custom.target is None and custom.seed == 0
    with pytest.raises(ValueError, match="needs its seed, variant and target"):
        Task(family="servefruit", scene=task.scene, instruction="x", goal_pddl=task.goal_pddl)


def test_a_cell_with_three_hands_plans_for_all_three():
    cell = wide_cell()
    extra = cell.hands[1].model_copy(update={"name": "third"})
    scene = read_scene(EXAMPLE).model_copy(
        update={"cell": cell.model_copy(update={"hands": (*cell.hands, extra)})}
    )
    run = plan_scene(scene, goal="(and (has_water green_cup))")
    assert run.report.success
    assert run.plan.hands == ("left", "right", "third")  # the cell's hands, in cell order
    assert "left right third - hand" in run.problem_pddl
