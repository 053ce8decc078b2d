"""The llmmap.scene/1 format: what loads, what is refused and why, and the cell as data."""

import json
import math
from pathlib import Path

import pytest
from pydantic import ValidationError

from llmmap.errors import InputError, SceneError
from llmmap.formats import read_scene, read_task, write_json_model
from llmmap.problem.initial_state import initial_atoms, scene_objects
from llmmap.scene.model import (
    Area,
    AreaLines,
    BoundingBox,
    Cell,
    Human,
    Position,
    Scene,
    SceneFile,
    SceneObject,
    nicol_cell,
)
from llmmap.scene.recognizer import Evidence, recognize
from llmmap.tasks.registry import generate

EXAMPLE = Path(__file__).parents[2] / "examples" / "scene.json"


def example_data() -> dict:
    return json.loads(EXAMPLE.read_text())


def write(tmp_path: Path, data: dict) -> Path:
    path = tmp_path / "scene.json"
    path.write_text(json.dumps(data))
    return path


def test_the_example_loads_with_its_cell_and_areas():
    scene = read_scene(EXAMPLE)
    assert scene.robot_cell.hand_names == ("left", "right")
    assert scene.lines == AreaLines()  # the NICOL view of the cell's two lines
    layout = recognize(scene)
    assert layout.area_name_of("red_block") == "left_area"
    assert layout.area_name_of("yellow_block") == "right_area"
    assert layout.area_name_of("handover_1") == "overlap_area"
    # A detector gave the green mug a box and no position: its area comes from the box.
    assert layout.recognition("green_cup").evidence == Evidence.BBOX
    assert layout.area_of("green_cup") == Area.LEFT


def test_a_scene_without_a_cell_is_the_nicol_cell_and_is_written_as_before():
    task = generate("servefruit", 4)
    assert task.scene.cell is None and task.scene.robot_cell == nicol_cell(task.scene.lines)
    dumped = json.loads(task.model_dump_json())
    assert "cell" not in dumped["scene"]
    assert all("label" not in o for o in dumped["scene"]["objects"])


def test_task_files_round_trip(tmp_path):
    task = generate("stackblock-5", 7)
    write_json_model(tmp_path / "task.json", task)
    assert read_task(tmp_path / "task.json") == task


def test_a_scene_file_round_trips_with_its_cell(tmp_path):
    scene = read_scene(EXAMPLE)
    write_json_model(tmp_path / "again.json", scene)
    text = (tmp_path / "again.json").read_text()
    assert text.lstrip().startswith('{\n  "format": "llmmap.scene/1"')
    assert read_scene(tmp_path / "again.json") == scene


def test_lines_given_twice_must_agree(tmp_path):
    data = example_data()
    data["lines"] = {"left_y": 0.25, "right_y": -0.2, "left_u": 280, "right_u": 360}
    with pytest.raises(InputError, match="area lines twice"):
        read_scene(write(tmp_path, data))


def test_unicode_labels_work_and_unicode_names_are_refused_clearly(tmp_path):
    data = example_data()
    data["objects"][0]["label"] = "der rote Würfel ✓"
    assert read_scene(write(tmp_path, data)).object("red_block").label == "der rote Würfel ✓"
    data["objects"][0]["name"] = "würfel"
    with pytest.raises(InputError, match="lowercase ASCII letters.*put any other spelling"):
        read_scene(write(tmp_path, data))


def bad(data: dict, where: list, value) -> dict:
    target = data
    for key in where[:-1]:
        target = target[key]
    if value is KeyError:
        del target[where[-1]]
    else:
        target[where[-1]] = value
    return data


@pytest.mark.parametrize(
    ("where", "value", "message"),
    [
        (["objects", 0, "kind"], "teapot", "unknown kind 'teapot'; known kinds: block"),
        (["objects", 1, "name"], "red_block", "names used twice in the scene: red_block"),
        (["objects", 0, "position", "y"], 1.5, "'red_block' at x 0.5, y 1.5 is off the table"),
        (["objects", 0, "position", "x"], math.nan, "finite number"),
        (["objects", 0, "position", "x"], math.inf, "finite number"),
        (["objects", 3, "bbox", "u_max"], 100, "bounding box needs u_min <= u_max"),
        (["objects", 0, "kind"], KeyError, "objects.0.kind: Field required"),
        (["human"], KeyError, "human: Field required"),
        (["format"], "llmmap.scene/2", "format 'llmmap.scene/1', found 'llmmap.scene/2'"),
        (["format"], KeyError, "found no format field"),
        (["objects", 0, "name"], "left", "'left' (already a hand)"),
        (["objects", 0, "name"], "overlap_area", "'overlap_area' (already an area)"),
        (["points", 0, "name"], "blue_cup_spot", "already the start point of blue_cup"),
        (["objects", 3, "bbox"], KeyError, "'green_cup' needs a position, a bbox or both"),
        (["cell", "hands", 0, "reaches"], ["left_area", "far_area"], "unknown areas far_area"),
        (["cell", "hands", 0, "home"], "right_area", "home area 'right_area' is not in reaches"),
        (["cell", "hands", 1, "name"], "left", "hand names used twice: left"),
        (["cell", "lines"], [{"name": "l", "y": 0.2, "u": 280}], "3 areas need 2 lines"),
        (
            ["cell", "lines", 1],
            {"name": "r", "y": 0.3, "u": 360},
            "lines go from the robot's left to its right",
        ),
    ],
)
def test_bad_scenes_are_refused_with_one_line_naming_the_problem(tmp_path, where, value, message):
    with pytest.raises(InputError) as error:
        read_scene(write(tmp_path, bad(example_data(), where, value)))
    assert message in str(error.value)
    assert "\n" not in str(error.value)


def test_nan_written_as_json_literal_is_refused(tmp_path):
    path = tmp_path / "scene.json"
    path.write_text(EXAMPLE.read_text().replace('"x": 0.5,', '"x": NaN,', 1))
    with pytest.raises(InputError, match="finite number"):
        read_scene(path)


# --- cells other than NICOL -------------------------------------------------------------


def four_area_cell() -> Cell:
    """Two hands, four strips: each hand has its own and reaches into the shared middle two."""
    return Cell.model_validate(
        {
            "name": "wide",
            "areas": [
                {"name": "far_left", "label": "the far left"},
                {"name": "mid_left", "label": "the middle left"},
                {"name": "mid_right", "label": "the middle right"},
                {"name": "far_right", "label": "the far right"},
            ],
            "lines": [
                {"name": "a", "y": 0.3, "u": 260},
                {"name": "b", "y": 0.0, "u": 320},
                {"name": "c", "y": -0.3, "u": 380},
            ],
            "hands": [
                {
                    "name": "left",
                    "mount": {"x": 0.3, "y": 0.5},
                    "home": "far_left",
                    "reaches": ["far_left", "mid_left", "mid_right"],
                },
                {
                    "name": "right",
                    "mount": {"x": 0.3, "y": -0.5},
                    "home": "far_right",
                    "reaches": ["far_right", "mid_right", "mid_left"],
                },
            ],
        }
    )


def block(name: str, y: float) -> SceneObject:
    return SceneObject(name=name, kind="block", color=name, position=Position(x=0.5, y=y))


def test_a_cell_with_four_areas_reads_areas_and_reach_from_its_data():
    scene = Scene(
        objects=(block("red", 0.5), block("blue", 0.1), block("green", -0.1), block("pink", 0.0)),
        points=(),
        human=Human(position=Position(x=1.25, y=-0.5)),
        cell=four_area_cell(),
    )
    layout = recognize(scene)
    assert [layout.area_name_of(n) for n in ("red", "blue", "green")] == [
        "far_left",
        "mid_left",
        "mid_right",
    ]
    # On a line between two areas both hands reach: the first of them.
    assert layout.area_name_of("pink") == "mid_left"
    assert layout.recognition("red").area is None
    assert layout.human_area_name == "far_right"
    with pytest.raises(SceneError, match="not an area of NICOL"):
        layout.area_of("red")
    atoms = initial_atoms(scene)
    assert ("arm_access", ("right", "mid_left")) in atoms
    assert ("arm_access", ("left", "far_right")) not in atoms
    assert {n for n, t in scene_objects(scene).items() if t == "area"} == {
        "far_left",
        "mid_left",
        "mid_right",
        "far_right",
    }


def test_a_box_on_a_line_counts_where_more_hands_reach():
    cell = nicol_cell()
    assert cell.area_at_u(280) == "overlap_area" and cell.area_at_y(-0.2) == "overlap_area"
    assert cell.area_at_u(279.9) == "left_area" and cell.area_at_y(-0.2001) == "right_area"


def test_a_cell_with_three_hands_gives_each_hand_its_facts_and_every_pair_partners():
    data = four_area_cell().model_dump()
    data["hands"] = [*data["hands"], {**data["hands"][1], "name": "third"}]
    scene = Scene(
        objects=(block("red", 0.5),),
        points=(),
        human=Human(position=Position(x=1.25, y=0.0)),
        cell=Cell.model_validate(data),
    )
    atoms = initial_atoms(scene)
    pairs = {a.args for a in atoms if a.predicate == "partners"}
    assert pairs == {("left", "right"), ("left", "third"), ("right", "third")}  # cell order
    third = {a for a in atoms if "third" in a.args and a.predicate != "partners"}
    assert {a.predicate for a in third} == {"control", "available", "arm_at", "arm_access"}
    assert scene_objects(scene)["third"] == "hand"


def test_an_object_with_only_a_box_uses_it_even_when_positions_are_preferred():
    cup = SceneObject(
        name="cup", kind="cup", bbox=BoundingBox(u_min=380, v_min=100, u_max=400, v_max=120)
    )
    scene = Scene(objects=(cup,), points=(), human=Human(position=Position(x=1.25, y=0.0)))
    assert recognize(scene, prefer=Evidence.POSITION).area_of("cup") == Area.RIGHT


def test_scene_file_and_plain_scene_convert_both_ways():
    scene = generate("servewater", 2).scene
    as_file = SceneFile.of(scene)
    assert as_file.format == "llmmap.scene/1" and as_file.scene() == scene
    with pytest.raises(ValidationError):
        SceneFile.model_validate({**scene.model_dump(), "format": "llmmap.scene/9"})


def test_the_readme_shows_the_example_scene_file_as_shipped():
    readme = (EXAMPLE.parents[1] / "README.md").read_text()
    start = readme.index('```json\n{\n  "format": "llmmap.scene/1"') + len("```json\n")
    shown = readme[start : readme.index("```", start)]
    assert json.loads(shown) == example_data()
