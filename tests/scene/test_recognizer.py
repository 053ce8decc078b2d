import pytest
from pydantic import ValidationError

from llmmap.errors import SceneError
from llmmap.scene.model import (
    Area,
    AreaLines,
    BoundingBox,
    Human,
    Position,
    Scene,
    SceneObject,
)
from llmmap.scene.recognizer import (
    Evidence,
    area_from_bbox,
    area_from_position,
    recognize,
)

LINES = AreaLines()


def box(u_min: float, u_max: float) -> BoundingBox:
    return BoundingBox(u_min=u_min, v_min=100, u_max=u_max, v_max=120)


def scene_with(*objects: SceneObject, human_y: float = 0.0) -> Scene:
    return Scene(objects=objects, points=(), human=Human(position=Position(x=1.25, y=human_y)))


@pytest.mark.parametrize(
    ("y", "area"),
    [
        (0.5, Area.LEFT),
        (0.21, Area.LEFT),
        (0.0, Area.OVERLAP),
        (-0.19, Area.OVERLAP),
        (-0.21, Area.RIGHT),
        (-0.6, Area.RIGHT),
    ],
)
def test_positions_on_each_side(y, area):
    assert area_from_position(Position(x=0.5, y=y), LINES) == area


@pytest.mark.parametrize("y", [0.2, -0.2])
def test_a_position_exactly_on_a_line_is_in_the_overlap(y):
    assert area_from_position(Position(x=0.5, y=y), LINES) == Area.OVERLAP


@pytest.mark.parametrize(
    ("u_min", "u_max", "area"),
    [
        (200, 240, Area.LEFT),
        (290, 350, Area.OVERLAP),
        (370, 420, Area.RIGHT),
        (270, 280, Area.LEFT),
    ],
)
def test_boxes_inside_one_area_straddle_nothing(u_min, u_max, area):
    assert area_from_bbox(box(u_min, u_max), LINES) == (area, None)


@pytest.mark.parametrize(
    ("u_min", "u_max", "area", "line"),
    [
        (270, 286, Area.LEFT, "left line"),  # centre 278
        (274, 294, Area.OVERLAP, "left line"),  # centre 284
        (350, 366, Area.OVERLAP, "right line"),  # centre 358
        (356, 380, Area.RIGHT, "right line"),  # centre 368
        (260, 400, Area.OVERLAP, "left line and right line"),
    ],
)
def test_straddling_boxes_are_decided_by_their_centre(u_min, u_max, area, line):
    assert area_from_bbox(box(u_min, u_max), LINES) == (area, line)


def test_straddling_boxes_are_reported_in_the_layout():
    cup = SceneObject(name="cup", kind="cup", position=Position(x=0.5, y=0.21), bbox=box(270, 286))
    block = SceneObject(
        name="block", kind="block", position=Position(x=0.5, y=0.0), bbox=box(300, 310)
    )
    layout = recognize(scene_with(cup, block))
    assert [(r.name, r.area, r.straddles) for r in layout.straddling] == [
        ("cup", Area.LEFT, "left line")
    ]


def test_the_box_is_preferred_over_the_position():
    # The position says left, the detector's box says right: the box wins unless told otherwise.
    odd = SceneObject(name="odd", kind="block", position=Position(x=0.5, y=0.4), bbox=box(400, 410))
    layout = recognize(scene_with(odd))
    assert layout.area_of("odd") == Area.RIGHT
    assert layout.items[0].evidence == Evidence.BBOX
    by_position = recognize(scene_with(odd), prefer=Evidence.POSITION)
    assert by_position.area_of("odd") == Area.LEFT
    assert by_position.items[0].evidence == Evidence.POSITION


def test_without_a_box_the_position_decides():
    plain = SceneObject(name="plain", kind="block", position=Position(x=0.5, y=-0.4))
    layout = recognize(scene_with(plain, human_y=0.3))
    assert layout.area_of("plain") == Area.RIGHT
    assert layout.items[0].evidence == Evidence.POSITION
    assert layout.human_area == Area.LEFT


def test_asking_for_an_unknown_name_is_a_scene_error():
    with pytest.raises(SceneError, match="no object or point named 'ghost'"):
        recognize(scene_with()).area_of("ghost")


@pytest.mark.parametrize(
    "corners",
    [
        {"u_min": 20, "v_min": 0, "u_max": 10, "v_max": 5},
        {"u_min": 0, "v_min": 9, "u_max": 10, "v_max": 5},
    ],
)
def test_malformed_boxes_are_rejected(corners):
    with pytest.raises(ValidationError, match="u_min <= u_max"):
        BoundingBox(**corners)


@pytest.mark.parametrize(
    ("lines", "message"),
    [
        ({"left_y": -0.2, "right_y": 0.2}, "right_y < left_y"),
        ({"left_y": 0.2, "right_y": 0.2}, "right_y < left_y"),
        ({"left_u": 360, "right_u": 280}, "left_u < right_u"),
    ],
)
def test_malformed_lines_are_rejected(lines, message):
    with pytest.raises(ValidationError, match=message):
        AreaLines(**lines)
