from llmmap.scene.describe import describe_scene
from llmmap.scene.model import (
    BoundingBox,
    Human,
    PointKind,
    Position,
    Scene,
    SceneObject,
    ScenePoint,
)
from llmmap.scene.recognizer import recognize
from llmmap.tasks.registry import generate


def test_every_object_and_point_is_described_with_its_area():
    scene = generate("servewater", 3).scene
    layout = recognize(scene)
    text = describe_scene(scene, layout)
    for o in scene.objects:
        line = next(line for line in text.splitlines() if line.startswith(f"- {o.name}:"))
        assert f"in {layout.area_of(o.name).pddl_name}" in line
        assert f"{o.name}_spot" in line
    for p in scene.points:
        line = next(line for line in text.splitlines() if line.startswith(f"- {p.name}:"))
        assert p.label in line
        assert ("not releasable" in line) == (not p.releasable)
    assert "blue cup" in text and "has water" in text
    assert f"Human: stands in front of the {layout.human_area.value} area" in text
    assert "Boxes on a line" not in text


def test_the_bowl_is_bulky_and_not_graspable():
    scene = generate("servefruit", 0).scene
    line = next(s for s in describe_scene(scene, recognize(scene)).splitlines() if "- bowl:" in s)
    assert "bulky" in line and "not graspable" in line


def test_boxes_on_a_line_are_listed():
    cup = SceneObject(
        name="cup",
        kind="cup",
        position=Position(x=0.5, y=0.21),
        bbox=BoundingBox(u_min=270, v_min=10, u_max=286, v_max=20),
    )
    tray = ScenePoint(
        name="tray", kind=PointKind.TRAY, label="the tray", position=Position(x=0.8, y=0)
    )
    scene = Scene(objects=(cup,), points=(tray,), human=Human(position=Position(x=1.2, y=0)))
    text = describe_scene(scene, recognize(scene))
    assert "- cup: crosses the left line, counted in left_area" in text
