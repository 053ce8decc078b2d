"""`llmmap scene`, `llmmap schema` and `llmmap plan --scene` as a user meets them."""

import io
import json
from pathlib import Path

import pytest

from llmmap.cli import main

from .test_cli import run_cli

EXAMPLES = Path(__file__).parents[1] / "examples"
SCENE = EXAMPLES / "scene.json"
GOAL = "(and (on red_block yellow_block) (is_free red_block))"


def test_scene_from_a_generated_task_has_no_answer_key(tmp_path, capsys):
    out = tmp_path / "scene.json"
    assert main(["scene", "--task", "servewater", "--seed", "3", "-o", str(out)]) == 0
    data = json.loads(out.read_text())
    assert data["format"] == "llmmap.scene/1"
    assert not {"goal_pddl", "target", "instruction", "family"} & set(data)
    assert "instruction:" in capsys.readouterr().out  # so the user knows what to ask


def test_scene_from_detections_then_plan_it(tmp_path, capsys):
    out = tmp_path / "scene.json"
    dets = str(EXAMPLES / "detections.json")
    assert main(["scene", "--from-detections", dets, "-o", str(out)]) == 0
    capsys.readouterr()
    code = main(["plan", "--scene", str(out), "--goal", GOAL])
    assert code == 0, capsys.readouterr()
    assert "the goal as read holds" in capsys.readouterr().out


def test_plan_prints_the_goal_as_read_in_words_and_pddl_before_the_plan(tmp_path, capsys):
    plan, pddl = tmp_path / "plan.json", tmp_path / "pddl"
    instruction = "stack the yellow block on the tray and the red block on top of it"
    args = ["plan", "--scene", str(SCENE), "--instruction", instruction, "--json", str(plan)]
    assert main([*args, "--pddl-dir", str(pddl)]) == 0
    out = capsys.readouterr().out
    words = [
        "  - the yellow block is at the tray in front of the person",
        "  - the red block rests on the yellow block",
        "  - the red block is free: nothing on it, no hand holding it",
    ]
    lines = out.splitlines()
    at = lines.index("goal as read:")
    assert lines[at + 1 : at + 4] == words
    assert lines[at + 4].strip().startswith("(and (object_at_point yellow_block tray)")
    assert out.index("goal as read:") < out.index("parallel steps")
    assert json.loads(plan.read_text())["format"] == "llmmap.plan/1"
    assert "(:goal" in (pddl / "problem.pddl").read_text()


def test_the_instruction_from_a_file_or_stdin(tmp_path, capsys, monkeypatch):
    text = "pour the water from the blue cup into the green cup\n"
    (tmp_path / "say.txt").write_text(text)
    say = str(tmp_path / "say.txt")
    assert main(["plan", "--scene", str(SCENE), "--instruction-file", say]) == 0
    first = capsys.readouterr().out
    monkeypatch.setattr("sys.stdin", io.StringIO(text))
    assert main(["plan", "--scene", str(SCENE), "--instruction-file", "-"]) == 0
    assert "the green mug holds water" in first and "the green mug holds water" in (
        capsys.readouterr().out
    )


def test_a_custom_task_file_validates_a_plan(tmp_path):
    scene = json.loads(SCENE.read_text())
    del scene["format"]
    task = {
        "format": "llmmap.task/1",
        "family": "custom",
        "scene": scene,
        "instruction": "put the red block on the yellow block",
        "goal_pddl": GOAL,
    }
    (tmp_path / "task.json").write_text(json.dumps(task))
    plan = tmp_path / "plan.json"
    assert main(["plan", "--scene", str(SCENE), "--goal", GOAL, "--json", str(plan)]) == 0
    assert main(["validate", str(tmp_path / "task.json"), str(plan)]) == 0
    assert main(["plan", "--task-file", str(tmp_path / "task.json")]) == 0


@pytest.mark.parametrize("what", ["scene", "task", "plan", "detections"])
def test_schema_prints_json_schema(what, capsys):
    assert main(["schema", what]) == 0
    schema = json.loads(capsys.readouterr().out)
    assert schema["type"] == "object" and "properties" in schema


def scene_with(tmp_path: Path, change) -> str:
    data = json.loads(SCENE.read_text())
    change(data)
    path = tmp_path / "bad_scene.json"
    path.write_text(json.dumps(data))
    return str(path)


def obj(field, value):
    def change(data):
        data["objects"][0][field] = value

    return change


@pytest.mark.parametrize(
    ("scene", "extra", "message"),
    [
        (obj("kind", "teapot"), [], "unknown kind 'teapot'"),
        (obj("name", "yellow_block"), [], "names used twice in the scene: yellow_block"),
        (obj("position", {"x": 2.0, "y": 0.1}), [], "off the table"),
        (obj("position", {"x": float("nan"), "y": 0.1}), [], "finite number"),
        (obj("bbox", {"u_min": 9, "v_min": 1, "u_max": 2, "v_max": 3}), [], "u_min <= u_max"),
        (lambda d: d.pop("points"), [], "points: Field required"),
        (lambda d: d.update(format="llmmap.scene/7"), [], "found 'llmmap.scene/7'"),
        (obj("name", "rouge_é"), [], "lowercase ASCII letters"),
        (None, ["--instruction", ""], "the instruction is empty"),
        (None, ["--instruction", "x" * 2001], "at most 2000"),
        (None, ["--instruction", "fill\x1bthe cup"], "control character (U+001B)"),
        (None, ["--goal", "fill the cup"], "not a PDDL goal"),
        (None, ["--goal", "(full green_cup)"], "unknown predicate 'full'"),
        (None, ["--goal", "(has_water teacup)"], "the scene has: blue_cup, green_cup"),
        (None, [], "say what to do"),
        (None, ["--task", "servewater"], "not both"),
    ],
)
def test_bad_input_exits_2_with_one_line_and_writes_nothing(tmp_path, scene, extra, message):
    path = scene_with(tmp_path, scene) if scene else str(SCENE)
    if scene is not None and not extra:
        extra = ["--goal", GOAL]
    plan = tmp_path / "plan.json"
    result = run_cli("plan", "--scene", path, *extra, "--json", str(plan), "--pddl-dir", "pd")
    assert result.returncode == 2, result.stderr
    assert message in result.stderr
    assert len(result.stderr.strip().splitlines()) == 1 and "Traceback" not in result.stderr
    assert not plan.exists() and not (tmp_path / "pd").exists()


def test_scene_needs_one_source_and_reports_bad_detections(tmp_path):
    assert run_cli("scene").returncode == 2
    dets = json.loads((EXAMPLES / "detections.json").read_text())
    box = {"u_min": 1, "v_min": 1, "u_max": 2, "v_max": 2}
    dets["detections"].append({"label": "teapot", "box": box})
    (tmp_path / "d.json").write_text(json.dumps(dets))
    out = tmp_path / "scene.json"
    result = run_cli("scene", "--from-detections", str(tmp_path / "d.json"), "-o", str(out))
    assert result.returncode == 2 and "'teapot' names no kind" in result.stderr
    assert len(result.stderr.strip().splitlines()) == 1 and not out.exists()


def test_plan_scene_with_an_llm_writer_shows_the_goal_it_wrote(monkeypatch, capsys):
    pytest.importorskip("openai")
    from .llm.fake_server import chat, fake_server

    monkeypatch.setenv("OPENAI_API_KEY", "sk-test")
    with fake_server(chat("(and (has_water green_cup))")) as server:
        code = main(
            ["plan", "--scene", str(SCENE), "--instruction", "fill the green mug"]
            + ["--llm", "openai:fake-model", "--base-url", server.url, "--llm-mode", "goal"]
        )
    out = capsys.readouterr().out
    assert code == 0
    assert "  - the green mug holds water" in out and "(openai:fake-model)" in out


def test_direct_planning_of_a_scene_needs_a_goal_to_check_against():
    result = run_cli(
        "plan", "--scene", str(SCENE), "--instruction", "fill it", "--llm", "replay:x", "--direct"
    )
    assert result.returncode == 2 and "--direct with --scene needs --goal" in result.stderr
