import random

import pytest

from llmmap.scene.camera import DEFAULT_CAMERA, Camera, bbox_for, seen_in_cell
from llmmap.scene.cells import shipped_cell
from llmmap.scene.model import Area, AreaLines, BoundingBox, Position
from llmmap.scene.recognizer import area_from_bbox, area_from_position

LINES = AreaLines()


@pytest.mark.parametrize(("y", "u"), [(0.2, 280.0), (-0.2, 360.0), (0.0, 320.0), (0.5, 220.0)])
def test_the_lines_on_the_table_project_onto_the_lines_in_the_image(y, u):
    assert DEFAULT_CAMERA.project(Position(x=0.5, y=y))[0] == pytest.approx(u)


def test_farther_away_is_higher_in_the_image():
    near = DEFAULT_CAMERA.project(Position(x=0.4, y=0.0))[1]
    far = DEFAULT_CAMERA.project(Position(x=0.9, y=0.0))[1]
    assert far < near


def test_the_camera_follows_other_area_lines():
    camera = Camera(lines=AreaLines(left_y=0.1, right_y=-0.3, left_u=100, right_u=500))
    assert camera.project(Position(x=0.5, y=0.1))[0] == pytest.approx(100)
    assert camera.project(Position(x=0.5, y=-0.3))[0] == pytest.approx(500)


def test_a_box_is_centred_on_the_object_and_as_wide_as_it():
    b = bbox_for(Position(x=0.5, y=0.0), 0.05)
    assert b.u_centre == pytest.approx(320)
    assert b.u_max - b.u_min == pytest.approx(0.05 * DEFAULT_CAMERA.u_per_m)
    assert b.v_min < b.v_max


def test_an_object_close_to_a_line_straddles_it_on_its_own_side():
    area, line = area_from_bbox(bbox_for(Position(x=0.5, y=0.21), 0.06), LINES)
    assert (area, line) == (Area.LEFT, "left line")
    area, line = area_from_bbox(bbox_for(Position(x=0.5, y=-0.19), 0.06), LINES)
    assert (area, line) == (Area.OVERLAP, "right line")


def test_box_and_position_agree_on_the_area():
    rng = random.Random(7)
    for _ in range(500):
        pos = Position(x=rng.uniform(0.3, 1.0), y=rng.uniform(-0.8, 0.8))
        if min(abs(pos.y - 0.2), abs(pos.y + 0.2)) < 1e-3:
            continue  # rounding to a tenth of a pixel may tip a centre that sits on a line
        area, _ = area_from_bbox(bbox_for(pos, rng.uniform(0.03, 0.2)), LINES)
        assert area == area_from_position(pos, LINES), pos


def test_a_box_is_placed_between_the_lines_of_its_own_cell():
    cell = shipped_cell("dual-nicol").cell  # columns 200, 280, 360, 440 at y 0.8, 0.4, -0.4, -0.8

    def at(u: float) -> float:
        return seen_in_cell(BoundingBox(u_min=u - 5, v_min=300, u_max=u + 5, v_max=320), cell).y

    assert at(320) == pytest.approx(0.0, abs=1e-3)
    assert at(240) == pytest.approx(0.6, abs=1e-3)
    assert at(400) == pytest.approx(-0.6, abs=1e-3)
    assert at(460) == pytest.approx(-0.9, abs=1e-3)  # beyond the last line, at its scale
