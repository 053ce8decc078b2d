import re
import struct
import subprocess
import sys
import xml.etree.ElementTree as ET
from pathlib import Path

import pytest

from llmmap.formats import read_json_model
from llmmap.plan.model import ParallelPlan, PlanAction
from llmmap.render import graph
from llmmap.render.draw import box_rect, lane_y
from llmmap.render.graph import plan_dot, render_dot_with_graphviz
from llmmap.render.layout import HAND_FILL, JOINT_FILL, cross_hand_edges, plan_boxes
from llmmap.render.pictures import render_plan_pictures, render_scene
from llmmap.scene.model import (
    BoundingBox,
    Human,
    PointKind,
    Position,
    Scene,
    SceneObject,
    ScenePoint,
)
from llmmap.tasks.model import StackBlockTarget, Task

FIXTURES = Path(__file__).parent.parent / "fixtures"
PNG_MAGIC = b"\x89PNG\r\n\x1a\n"
SVG_NS = "{http://www.w3.org/2000/svg}"


@pytest.fixture
def handover_plan() -> ParallelPlan:
    return read_json_model(FIXTURES / "handover_two_blocks.plan.json", ParallelPlan, "plan")


@pytest.fixture
def joint_plan() -> ParallelPlan:
    """Each hand readies itself, then both carry the box together."""

    def act(name: str, *args: str, hands: tuple[str, ...]) -> PlanAction:
        return PlanAction(action=name, args=args, hands=hands)

    return ParallelPlan(
        makespan=3,
        steps=(
            (
                act("grasp", "left", "b1", "b1_spot", "left_area", hands=("left",)),
                act("grasp", "right", "b2", "b2_spot", "right_area", hands=("right",)),
            ),
            (
                act("release", "left", "b1", "b1_spot", "left_area", hands=("left",)),
                act("release", "right", "b2", "b2_spot", "right_area", hands=("right",)),
            ),
            (
                act(
                    "co_hold",
                    *("left", "right", "box", "box_spot", "overlap_area"),
                    hands=("left", "right"),
                ),
            ),
        ),
        order=((0, 2), (1, 3), (0, 3), (2, 4), (3, 4)),
    )


@pytest.fixture
def task() -> Task:
    def point(name: str, kind: PointKind, x: float, y: float) -> ScenePoint:
        return ScenePoint(name=name, kind=kind, label=name, position=Position(x=x, y=y))

    scene = Scene(
        objects=(
            SceneObject(name="b1", kind="block", color="red", position=Position(x=0.6, y=0.5)),
            SceneObject(name="b2", kind="block", color="blue", position=Position(x=0.7, y=-0.4)),
            SceneObject(
                name="cup", kind="cup", color="no-such-colour", position=Position(x=0.5, y=0)
            ),
        ),
        points=(
            point("tray", PointKind.TRAY, 0.8, 0.35),
            point("hand1", PointKind.HANDOVER, 0.65, 0.0),
            point("left_origin", PointKind.HAND_ORIGIN, 0.45, 0.4),
            point("right_origin", PointKind.HAND_ORIGIN, 0.45, -0.4),
        ),
        human=Human(position=Position(x=1.15, y=-0.3)),
    )
    return Task(
        family="stackblock-2",
        seed=0,
        variant="hand-made",
        scene=scene,
        instruction="Put the blue block on the red one on the tray.",
        goal_pddl="(and (on b2 b1))",
        target=StackBlockTarget(piles=(("b1", "b2"),), tray="tray"),
    )


def png_size(path: Path) -> tuple[int, int]:
    data = path.read_bytes()
    assert data[:8] == PNG_MAGIC, f"{path.name} is not a PNG"
    return struct.unpack(">II", data[16:24])


def svg_label(svg: Path, index: int) -> list[str]:
    """Return the text lines matplotlib wrote for one action's label."""
    root = ET.parse(svg).getroot()
    group = root.find(f".//{SVG_NS}g[@id='a{index}-label']")
    assert group is not None, f"no label for action {index} in {svg.name}"
    return [t.text or "" for t in group.iter(f"{SVG_NS}text")]


def test_all_pictures_are_written(handover_plan, task, tmp_path, monkeypatch):
    monkeypatch.setattr(graph.shutil, "which", lambda _: None)
    written = render_plan_pictures(handover_plan, task, tmp_path / "out")
    names = {"gantt.png", "gantt.svg", "plan.dot", "plan.svg", "scene.png"}
    assert set(written) == names
    for name in names:
        assert written[name] == tmp_path / "out" / name
        assert written[name].stat().st_size > 500, name
    gantt_w, gantt_h = png_size(written["gantt.png"])
    assert 800 <= gantt_w <= 4000 and 300 <= gantt_h <= 1000
    assert gantt_w > gantt_h  # a lane per hand, long along the steps
    assert min(png_size(written["scene.png"])) >= 500
    for svg in ("gantt.svg", "plan.svg"):
        assert ET.parse(written[svg]).getroot().tag == f"{SVG_NS}svg"


def test_gantt_grows_with_the_makespan(handover_plan, joint_plan, task, tmp_path):
    long = png_size(render_plan_pictures(handover_plan, task, tmp_path / "a")["gantt.png"])[0]
    short = png_size(render_plan_pictures(joint_plan, task, tmp_path / "b")["gantt.png"])[0]
    assert long > short


def test_dot_has_a_node_per_action_and_an_edge_per_order_pair(handover_plan):
    dot = plan_dot(handover_plan)
    nodes = dict(re.findall(r'^\s*a(\d+) \[label=.*fillcolor="([^"]+)"', dot, re.M))
    assert sorted(int(n) for n in nodes) == list(range(len(handover_plan.actions)))
    for n, action in enumerate(handover_plan.actions):
        assert nodes[str(n)] == HAND_FILL[action.hands[0]]
        assert action.action in re.search(rf"^\s*a{n} \[label=\"([^\"]*)\"", dot, re.M)[1]
    edges = [(int(a), int(b)) for a, b in re.findall(r"a(\d+) -> a(\d+)", dot)]
    assert edges == list(handover_plan.order)


def test_dot_groups_each_step_in_one_rank(handover_plan):
    dot = plan_dot(handover_plan)
    ranks = re.findall(r"\{ rank=same; ([^}]*)\}", dot)
    assert [r.split() for r in ranks] == [
        ["a0;", "a1;"],
        ["a2;", "a3;"],
        ["a4;", "a5;"],
        ["a6;"],
        ["a7;"],
        ["a8;"],
    ]


def test_dot_colours_joint_actions_apart(joint_plan):
    fills = re.findall(r'fillcolor="([^"]+)"', plan_dot(joint_plan))
    assert fills == [HAND_FILL["left"], HAND_FILL["right"]] * 2 + [JOINT_FILL]


def test_joint_actions_span_both_lanes(joint_plan):
    boxes = plan_boxes(joint_plan)
    assert [b.lanes for b in boxes] == [(0,), (1,), (0,), (1,), (0, 1)]
    assert [b.joint for b in boxes] == [False] * 4 + [True]
    left, right, joint = (box_rect(b, 2, 0.8, 0.6) for b in (boxes[0], boxes[1], boxes[4]))
    assert left.y0 > right.y1  # LEFT is the upper lane
    assert joint.y0 <= lane_y(1, 2) < lane_y(0, 2) <= joint.y1
    assert joint.y0 == right.y0 and joint.y1 == left.y1


def test_labels_name_skill_object_and_where(handover_plan):
    labels = [b.label for b in plan_boxes(handover_plan)]
    assert labels[0] == "grasp\nb1"  # at its own starting spot: nothing to add
    assert labels[2] == "move_to\nb1\n→ tray"
    assert labels[6] == "grasp\nb2\n@ hand1"
    assert labels[7] == "move_above\nb2\n→ b1"


def test_only_edges_between_different_hands_are_cross_hand(handover_plan, joint_plan):
    assert cross_hand_edges(handover_plan) == [(5, 6)]
    assert cross_hand_edges(joint_plan) == [(0, 3)]


def test_svgs_contain_every_action_label(handover_plan, joint_plan, task, tmp_path):
    for plan, where in ((handover_plan, "h"), (joint_plan, "j")):
        written = render_plan_pictures(plan, task, tmp_path / where)
        for box in plan_boxes(plan):
            for svg in ("gantt.svg", "plan.svg"):
                assert svg_label(written[svg], box.index) == box.label.splitlines()


def edge_ids(svg: Path) -> set[tuple[int, int]]:
    root = ET.parse(svg).getroot()
    found = (re.fullmatch(r"a(\d+)-a(\d+)", g.get("id", "")) for g in root.iter(f"{SVG_NS}g"))
    return {(int(m[1]), int(m[2])) for m in found if m}


def test_graph_draws_every_order_edge_and_gantt_the_cross_hand_ones(joint_plan, task, tmp_path):
    written = render_plan_pictures(joint_plan, task, tmp_path)
    assert edge_ids(written["plan.svg"]) == set(joint_plan.order)
    assert edge_ids(written["gantt.svg"]) == {(0, 3)}


def test_scene_picture_is_a_png(task, tmp_path):
    path = render_scene(task.scene, tmp_path / "deep" / "scene.png")
    w, h = png_size(path)
    assert w > h >= 500


def test_scene_names_the_area_of_a_box_on_a_line(task, tmp_path):
    on_line = BoundingBox(u_min=270, v_min=200, u_max=300, v_max=230)  # left line at u = 280
    cup = task.scene.objects[2].model_copy(update={"bbox": on_line})
    scene = task.scene.model_copy(update={"objects": (*task.scene.objects[:2], cup)})
    texts = {
        t.text for t in ET.parse(render_scene(scene, tmp_path / "s.svg")).iter(f"{SVG_NS}text")
    }
    assert "cup [overlap]" in texts and "b1" in texts


def test_graphviz_is_used_when_present(handover_plan, task, tmp_path, monkeypatch):
    fake = tmp_path / "bin" / "dot"
    fake.parent.mkdir()
    # Stands in for Graphviz: copies its input to the -o file.
    fake.write_text('#!/bin/sh\ncp "$2" "$4"\n')
    fake.chmod(0o755)
    monkeypatch.setattr(graph.shutil, "which", lambda _: str(fake))
    written = render_plan_pictures(handover_plan, task, tmp_path / "out")
    assert written["plan.graphviz.svg"].read_text() == written["plan.dot"].read_text()


def test_a_failing_graphviz_is_skipped(tmp_path, monkeypatch):
    fake = tmp_path / "dot"
    fake.write_text("#!/bin/sh\nexit 3\n")
    fake.chmod(0o755)
    monkeypatch.setattr(graph.shutil, "which", lambda _: str(fake))
    (tmp_path / "plan.dot").write_text("digraph plan {}\n")
    assert render_dot_with_graphviz(tmp_path / "plan.dot", tmp_path / "plan.gv.svg") is None


def test_importing_the_pictures_does_not_load_matplotlib():
    code = "import sys, llmmap.render.pictures; print('matplotlib' in sys.modules)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "False"
