"""A detector's output (llmmap.detections/1) becomes a scene through the recognizer."""

import json
from pathlib import Path

import pytest

from llmmap.errors import InputError, SceneError
from llmmap.formats import read_detections
from llmmap.scene.detections import Detections, scene_from_detections
from llmmap.scene.model import PointKind
from llmmap.scene.recognizer import recognize

EXAMPLE = Path(__file__).parents[2] / "examples" / "detections.json"


def example() -> dict:
    return json.loads(EXAMPLE.read_text())


def scene_of(data: dict):
    return scene_from_detections(Detections.model_validate(data))


def test_the_example_becomes_a_scene_with_areas_from_the_boxes():
    scene = scene_from_detections(read_detections(EXAMPLE))
    layout = recognize(scene)
    # The weak "cup" (score 0.2, below min_score 0.5) is dropped.
    assert [o.name for o in scene.objects] == ["red_block", "yellow_block", "blue_cup", "green_cup"]
    assert {o.name: layout.area_name_of(o.name) for o in scene.objects} == {
        "red_block": "left_area",
        "yellow_block": "right_area",
        "blue_cup": "right_area",
        "green_cup": "left_area",
    }
    blue = scene.object("blue_cup")
    assert blue.color == "blue" and blue.container and blue.has_water and blue.position is None
    assert not scene.object("green_cup").has_water
    tray = scene.point("tray")
    assert tray.kind == PointKind.TRAY and layout.area_name_of("tray") == "overlap_area"
    # The person's box is over the middle: the serve point goes in front of them.
    assert -0.2 < scene.human.position.y < 0.2
    assert scene.point("serve_point").position.y == scene.human.position.y
    assert {p.name for p in scene.points} >= {"left_origin", "handover_1", "handover_2"}


def test_given_positions_are_kept_and_names_are_made_unique():
    data = example()
    data["detections"][0]["position"] = {"x": 0.5, "y": 0.45}
    data["detections"].append(
        {"label": "red block", "box": {"u_min": 150, "v_min": 395, "u_max": 168, "v_max": 413}}
    )
    scene = scene_of(data)
    assert scene.object("red_block").position.y == 0.45
    assert scene.object("red_block_2").color == "red"


def test_a_brown_box_carries_the_store_point_and_fruit_is_named_by_its_word():
    data = example()
    data["detections"] += [
        {"label": "brown box", "box": {"u_min": 180, "v_min": 330, "u_max": 230, "v_max": 370}},
        {"label": "apple", "box": {"u_min": 370, "v_min": 380, "u_max": 384, "v_max": 394}},
        {"label": "big bowl", "box": {"u_min": 290, "v_min": 380, "u_max": 340, "v_max": 420}},
    ]
    scene = scene_of(data)
    store = scene.point("store_point")
    assert store.kind == PointKind.STORE and store.label == "the store point on the brown box"
    assert scene.object("apple").kind == "fruit"
    bowl = scene.object("big_bowl")
    assert bowl.bulky and bowl.container


@pytest.mark.parametrize(
    ("change", "message"),
    [
        (lambda d: d["detections"].append({"label": "teapot", "box": BOX}), "names no kind"),
        (lambda d: d["detections"].pop(5), "no person among the detections"),
        (
            lambda d: d["detections"].append({"label": "café cup", "box": BOX}),
            "does not make an ASCII name",
        ),
    ],
)
def test_what_cannot_become_a_scene_says_what_to_add(change, message):
    data = example()
    change(data)
    with pytest.raises(SceneError, match=message):
        scene_of(data)


BOX = {"u_min": 500, "v_min": 300, "u_max": 520, "v_max": 320}


def test_a_detection_may_name_its_object_when_the_label_is_not_english():
    data = example()
    data["detections"].append({"label": "café cup", "box": BOX, "name": "yellow_cup"})
    scene = scene_of(data)
    assert scene.object("yellow_cup").label == "the café cup"


def test_a_bad_detections_file_is_one_input_error(tmp_path):
    data = example()
    data["detections"][0]["box"]["u_max"] = 10
    path = tmp_path / "dets.json"
    path.write_text(json.dumps(data))
    with pytest.raises(InputError, match="detections.0.box: .*u_min <= u_max"):
        read_detections(path)
