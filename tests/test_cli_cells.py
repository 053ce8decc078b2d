"""`llmmap cells` and `--cell` as a user meets them: listings, exit codes, one-line errors."""

import json

import pytest

from llmmap.cli import main
from llmmap.formats import read_scene, read_task
from llmmap.scene.cells import shipped_cell
from llmmap.scene.model import Cell, Table


def run(capsys, *args: str) -> tuple[int, str, str]:
    code = main(list(args))
    captured = capsys.readouterr()
    return code, captured.out, captured.err


def one_line_error(err: str, *words: str) -> None:
    assert err.count("\n") == 1 and err.startswith("llmmap: error:"), err
    for word in words:
        assert word in err, err


def test_cells_lists_every_cell_with_its_hands_reach_areas_and_table(capsys):
    code, out, _ = run(capsys, "cells")
    assert code == 0
    for name in ("nicol:", "dual-nicol:", "three-arm:"):
        assert name in out
    # dual-nicol: each hand's row marks its home (H) and the other area it reaches (x).
    rows = {
        line.split()[0]: line.split()[1:6]
        for line in out.splitlines()
        if "mount" not in line
        and line.strip().split(" ")[0] in ("left1", "right1", "left2", "right2")
    }
    assert rows == {
        "left1": ["H", "x", ".", ".", "."],
        "right1": [".", "x", "H", ".", "."],
        "left2": [".", ".", "H", "x", "."],
        "right2": [".", ".", ".", "x", "H"],
    }
    assert "table: x 0.3..1, y 1.3..-1.3" in out
    assert "left_overlap_area (y 0.8..0.4)" in out
    assert "the right robot's left hand" in out


def test_cells_json_gives_each_cell_as_a_scene_file_holds_it(capsys):
    code, out, _ = run(capsys, "cells", "--json")
    assert code == 0
    cells = json.loads(out)
    assert [c["name"] for c in cells] == ["nicol", "dual-nicol", "three-arm"]
    for c in cells:
        assert Cell.model_validate(c["cell"]) == shipped_cell(c["name"]).cell
        assert Table.model_validate(c["table"]) == shipped_cell(c["name"]).table
    hands = {h["name"]: h["reaches"] for h in cells[2]["cell"]["hands"]}
    assert hands["middle"] == ["left_overlap_area", "middle_area", "right_overlap_area"]


def test_generate_on_a_cell_works_like_the_other_families(tmp_path, capsys):
    paths = [tmp_path / f"{n}.json" for n in "abc"]
    for path, seed in zip(paths, ("3", "3", "4"), strict=True):
        args = ("generate", "--task", "stackblock-8", "--cell", "dual-nicol", "--seed", seed)
        code, out, _ = run(capsys, *args, "-o", str(path))
        assert code == 0 and "on dual-nicol" in out
    assert paths[0].read_text() == paths[1].read_text() != paths[2].read_text()
    task = read_task(paths[0])
    assert task.scene.robot_cell.name == "dual-nicol" and len(task.scene.objects) == 8


def test_scene_of_a_task_on_a_cell_carries_the_cell(tmp_path, capsys):
    path = tmp_path / "scene.json"
    code, _, err = run(
        capsys, "scene", "--task", "handover-chain", "--cell", "three-arm", "-o", str(path)
    )
    assert code == 0, err
    assert read_scene(path).robot_cell == shipped_cell("three-arm").cell


@pytest.mark.parametrize(
    "args",
    [
        ("generate", "--task", "stackblock-8"),
        ("plan", "--task", "stackblock-8"),
        ("scene", "--task", "stackblock-8"),
        ("bench", "--families", "stackblock-8", "--runs", "1"),
    ],
)
def test_an_unknown_cell_exits_2_with_the_list(tmp_path, capsys, args):
    extra = ("--out", str(tmp_path / "store")) if args[0] == "bench" else ()
    code, _, err = run(capsys, *args, *extra, "--cell", "quad")
    assert code == 2
    one_line_error(err, "unknown cell 'quad'", "nicol, dual-nicol, three-arm")


def test_a_nicol_only_family_is_refused_on_another_cell(tmp_path, capsys):
    code, _, err = run(capsys, "generate", "--task", "servewater", "--cell", "dual-nicol")
    assert code == 2
    one_line_error(err, "'servewater' is laid out for the nicol cell only", "stackblock-8")
    bench = ("bench", "--families", "servewater", "--runs", "1", "--out", str(tmp_path / "b"))
    code, _, err = run(capsys, *bench, "--cell", "three-arm")
    assert code == 2
    one_line_error(err, "'servewater' is laid out for the nicol cell only")
    assert not (tmp_path / "b").exists()


@pytest.fixture
def dual_task(tmp_path, capsys):
    path = tmp_path / "dual.json"
    assert (
        main(["generate", "--task", "handover-chain", "--cell", "dual-nicol", "-o", str(path)]) == 0
    )
    capsys.readouterr()
    return path


def test_a_task_file_on_another_cell_than_cell_is_refused_naming_both(dual_task, capsys):
    code, _, err = run(capsys, "plan", "--task-file", str(dual_task), "--cell", "nicol")
    assert code == 2
    one_line_error(err, "is on cell 'dual-nicol', not 'nicol' (--cell)")


def test_simulate_checks_the_cell_before_anything_else(dual_task, tmp_path, capsys):
    plan = tmp_path / "missing-plan.json"
    code, _, err = run(capsys, "simulate", str(dual_task), str(plan), "--cell", "three-arm")
    assert code == 2
    one_line_error(err, "'dual-nicol', not 'three-arm'")


def test_a_scene_without_a_cell_is_on_nicol(tmp_path, capsys):
    path = tmp_path / "scene.json"
    assert main(["scene", "--task", "stackblock-4", "-o", str(path)]) == 0
    goal = ("--goal", "(and (is_free red_block))")
    code, _, err = run(capsys, "plan", "--scene", str(path), "--cell", "three-arm", *goal)
    assert code == 2
    one_line_error(err, "is on cell 'nicol', not 'three-arm'")


def test_cell_naming_the_inputs_own_cell_plans_as_without_it(tmp_path, capsys):
    path = tmp_path / "task.json"
    assert main(["generate", "--task", "stackblock-4", "--seed", "2", "-o", str(path)]) == 0
    plan = tmp_path / "plan.json"
    code, _, err = run(
        capsys, "plan", "--task-file", str(path), "--cell", "nicol", "--json", str(plan)
    )
    assert code == 0, err
    assert json.loads(plan.read_text())["hands"] == ["left", "right"]


def test_a_scene_cell_called_like_a_shipped_one_but_different_is_refused(tmp_path, capsys):
    path = tmp_path / "scene.json"
    assert main(["scene", "--task", "stackblock-4", "-o", str(path)]) == 0
    scene = json.loads(path.read_text())
    scene["cell"] = shipped_cell("nicol").cell.model_dump(mode="json")
    scene["cell"]["hands"][1]["reaches"] = ["right_area", "overlap_area", "left_area"]
    path.write_text(json.dumps(scene))
    goal = ("--goal", "(and (is_free red_block))")
    code, _, err = run(capsys, "plan", "--scene", str(path), "--cell", "nicol", *goal)
    assert code == 2
    one_line_error(err, "areas, hands or reach differ from the shipped 'nicol'")


def test_a_bench_store_remembers_its_cell(tmp_path, capsys):
    store = str(tmp_path / "store")
    bench = ("bench", "--families", "handover-chain", "--runs", "1", "--out", store)
    code, out, err = run(capsys, *bench, "--methods", "llm+map")
    assert code == 0, err
    manifest = json.loads((tmp_path / "store" / "bench.json").read_text())
    assert manifest["settings"]["cell"] == "nicol"
    code, _, err = run(capsys, *bench, "--methods", "llm+map", "--resume", "--cell", "three-arm")
    assert code == 2
    one_line_error(err, "cell 'nicol' → 'three-arm'")
