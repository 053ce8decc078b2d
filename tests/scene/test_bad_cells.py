"""Bad cells in a scene file: exit 2 and one line on stderr naming what is wrong."""

import json
from pathlib import Path

import pytest
from pydantic import ValidationError

from llmmap.cli import main
from llmmap.scene.cells import ShippedCell, shipped_cells
from llmmap.scene.model import Table

EXAMPLE = Path(__file__).parents[2] / "examples" / "scene.json"
GOAL = "(and (is_free red_block))"


def example() -> dict:
    return json.loads(EXAMPLE.read_text())


def plan_scene(tmp_path, scene: dict, capsys) -> tuple[int, str]:
    path = tmp_path / "scene.json"
    path.write_text(json.dumps(scene))
    code = main(["plan", "--scene", str(path), "--goal", GOAL])
    err = capsys.readouterr().err
    return code, err


def hand(scene: dict, name: str) -> dict:
    return next(h for h in scene["cell"]["hands"] if h["name"] == name)


def refused(tmp_path, scene: dict, capsys, *words: str) -> str:
    code, err = plan_scene(tmp_path, scene, capsys)
    assert code == 2, err
    assert err.count("\n") == 1 and "Traceback" not in err, err
    for word in words:
        assert word in err, err
    return err


def test_the_example_scene_plans(tmp_path, capsys):
    code, err = plan_scene(tmp_path, example(), capsys)
    assert code == 0, err


def test_a_hand_that_reaches_no_area(tmp_path, capsys):
    scene = example()
    hand(scene, "right")["reaches"] = []
    refused(tmp_path, scene, capsys, "hand 'right' reaches no area")


def test_a_line_outside_the_table(tmp_path, capsys):
    scene = example()
    scene["cell"]["lines"][0]["y"] = 0.9  # the table ends at y 0.8
    refused(tmp_path, scene, capsys, "'left line' at y 0.9 is not inside the table", "tile")


def test_a_line_on_the_tables_edge_leaves_an_empty_area(tmp_path, capsys):
    scene = example()
    scene["cell"]["lines"][1]["y"] = -0.8
    refused(tmp_path, scene, capsys, "'right line' at y -0.8", "do not tile the table")


def test_lines_out_of_order(tmp_path, capsys):
    scene = example()
    lines = scene["cell"]["lines"]
    lines[0]["y"], lines[1]["y"] = lines[1]["y"], lines[0]["y"]
    refused(tmp_path, scene, capsys, "lines go from the robot's left to its right")


def test_duplicate_hand_names(tmp_path, capsys):
    scene = example()
    hand(scene, "right")["name"] = "left"
    refused(tmp_path, scene, capsys, "hand names used twice: left")


def test_a_hand_named_like_an_area(tmp_path, capsys):
    scene = example()
    scene["cell"]["hands"][1]["name"] = "overlap_area"
    refused(tmp_path, scene, capsys, "names used for a hand and an area: overlap_area")


def right_hand_in_the_middle_only(scene: dict) -> dict:
    right = hand(scene, "right")
    right["reaches"], right["home"] = ["overlap_area"], "overlap_area"
    return scene


def test_an_area_no_hand_reaches(tmp_path, capsys):
    scene = right_hand_in_the_middle_only(example())
    scene["objects"] = [o for o in scene["objects"] if o["name"] in ("red_block", "green_cup")]
    refused(tmp_path, scene, capsys, "no hand reaches right_area")


def test_objects_no_hand_reaches_are_named_with_their_areas(tmp_path, capsys):
    scene = right_hand_in_the_middle_only(example())
    err = refused(tmp_path, scene, capsys, "cannot reach")
    assert "yellow_block (in right_area)" in err and "blue_cup (in right_area)" in err
    assert "red_block" not in err.split("cannot reach")[1]


def test_the_shipped_cells_fit_their_tables_and_a_pandas_reach():
    """Every area a hand reaches lies, where objects go (x 0.40-0.72), within a Franka
    Panda's reach (0.855 m) of its mount."""
    for shipped in shipped_cells():
        cell, table = shipped.cell, shipped.table
        cell.check_on(table)
        cuts = [table.y_max, *(line.y for line in cell.lines), table.y_min]
        for h in cell.hands:
            for area in h.reaches:
                i = cell.area_names.index(area)
                hi, lo = cuts[i], cuts[i + 1]
                for x in (0.40, 0.72):
                    for y in (lo, hi):
                        dist = (
                            (x - h.mount.x) ** 2 + (y - h.mount.y) ** 2 + (0.83 - h.mount.z) ** 2
                        ) ** 0.5
                        assert dist <= 0.855, (shipped.name, h.name, area, x, y, dist)


def test_a_shipped_cell_must_fit_its_table():
    dual = next(c for c in shipped_cells() if c.name == "dual-nicol")
    with pytest.raises(ValidationError, match="'left line' at y 0.8 is not inside the table"):
        ShippedCell(name="x", summary="x", cell=dual.cell, table=Table())
