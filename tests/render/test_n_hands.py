"""Pictures and tables of plans on cells with three and four hands (hand-written plan/1 files:
joint skills name their two hands first, in the cell's order)."""

import re
import xml.etree.ElementTree as ET
from pathlib import Path

import pytest
from rich.console import Console

from llmmap.formats import read_plan, read_task
from llmmap.plan.model import ParallelPlan, PlanAction
from llmmap.render import graph
from llmmap.render.draw import segment_rects
from llmmap.render.layout import (
    HAND_FILL,
    JOINT_FILL,
    OTHER_FILL,
    hand_colours,
    in_cell_order,
    lane_hands,
    plan_boxes,
)
from llmmap.render.pictures import render_plan_pictures, render_scene
from llmmap.render.scene_view import area_caption, area_fills
from llmmap.render.terminal import steps_table
from llmmap.scene.model import (
    Cell,
    CellArea,
    CellHand,
    CellLine,
    Human,
    Position,
    Scene,
    SceneObject,
    Table,
    nicol_cell,
)
from llmmap.tasks.model import Task

FIXTURES = Path(__file__).parent / "fixtures"
SVG_NS = "{http://www.w3.org/2000/svg}"


def load(name: str):
    return read_plan(FIXTURES / f"{name}.plan.json"), read_task(FIXTURES / f"{name}.task.json")


@pytest.fixture(autouse=True)
def no_graphviz(monkeypatch):
    monkeypatch.setattr(graph.shutil, "which", lambda _: None)


def pixels(png: Path):
    """The picture's pixels as 0..255 RGB integers, one row per pixel."""
    import matplotlib.image

    rgb = matplotlib.image.imread(png)[..., :3]
    return (rgb * 255).round().astype(int).reshape(-1, 3)


def rgb(colour: str) -> tuple[int, int, int]:
    return tuple(int(colour[i : i + 2], 16) for i in (1, 3, 5))


def on_white(colour: str, alpha: float = 0.45) -> tuple[int, int, int]:
    """The colour a fill of this alpha shows over the white page."""
    return tuple(round(alpha * c + (1 - alpha) * 255) for c in rgb(colour))


def count(px, colour: tuple[int, int, int], tolerance: int = 0) -> int:
    import numpy as np

    return int((np.abs(px - np.array(colour)).max(axis=1) <= tolerance).sum())


def svg_texts(svg: Path) -> list[str]:
    return [t.text or "" for t in ET.parse(svg).iter(f"{SVG_NS}text")]


def svg_fill(svg: Path, gid: str) -> str:
    group = ET.parse(svg).getroot().find(f".//{SVG_NS}g[@id='{gid}']")
    assert group is not None, f"nothing drawn with id {gid} in {svg.name}"
    return re.search(r"fill: (#[0-9a-f]{6})", group.find(f"{SVG_NS}path").get("style"))[1]


# --- colours ---------------------------------------------------------------------------


def test_left_and_right_keep_the_papers_colours_in_any_cell():
    for hands in (("left", "right"), ("left", "middle", "right"), ("right", "x", "left")):
        colours = hand_colours(hands)
        assert colours["left"][0] == HAND_FILL["left"]
        assert colours["right"][0] == HAND_FILL["right"]


@pytest.mark.parametrize("n", [3, 4, 8, 12])
def test_every_hand_gets_its_own_colour(n):
    hands = tuple(f"arm{i}" for i in range(n))
    fills = [fill for fill, _ in hand_colours(hands).values()]
    edges = [edge for _, edge in hand_colours(hands).values()]
    assert len(set(fills)) == n and len(set(edges)) == n
    assert JOINT_FILL not in fills and OTHER_FILL not in fills


# --- lanes and boxes -------------------------------------------------------------------


def test_four_hands_get_four_lanes_in_the_cells_order():
    plan, task = load("dual_nicol")
    assert lane_hands(plan) == task.scene.robot_cell.hand_names == plan.hands
    boxes = plan_boxes(plan)
    step10 = {b.skill: b.lanes for b in boxes if b.step == 9}
    assert step10 == {"co_hold": (1, 2), "grasp": (3,)}  # right1 and left2; right2 beside
    assert [b.lanes for b in boxes if b.step == 0] == [(0,), (3,)]
    colours = hand_colours(plan.hands)
    for b in boxes:
        if not b.joint:
            assert b.fill == colours[plan.hands[b.top]][0]
    assert {b.fill for b in boxes if b.joint} == {JOINT_FILL}


def test_a_plan_file_without_its_hands_gets_a_lane_per_acting_hand():
    plan, _ = load("three_arm")
    bare = ParallelPlan(makespan=plan.makespan, steps=plan.steps, order=plan.order)
    assert set(lane_hands(bare)) == {"left", "middle", "right"}
    assert len(plan_boxes(bare)) == len(plan.actions)


def joint_over_a_lane() -> ParallelPlan:
    """left1 and left2 lift the box while right1, whose lane lies between theirs, grasps."""

    def act(name: str, *args: str, hands: tuple[str, ...]) -> PlanAction:
        return PlanAction(action=name, args=args, hands=hands)

    return ParallelPlan(
        hands=("left1", "right1", "left2", "right2"),
        makespan=1,
        steps=(
            (
                act("co_hold", "left1", "left2", "box", "box_spot", "a", hands=("left1", "left2")),
                act("grasp", "right1", "b1", "b1_spot", "a", hands=("right1",)),
            ),
        ),
    )


def test_a_joint_skill_does_not_cover_the_lane_of_a_hand_between_its_hands(tmp_path):
    plan = joint_over_a_lane()
    joint, grasp = plan_boxes(plan)
    assert joint.segments == ((0, 0), (2, 2))
    parts = segment_rects(joint, 4, 0.8, 0.6)
    middle = segment_rects(grasp, 4, 0.8, 0.6)[0]
    assert len(parts) == 2
    assert parts[0].y0 > middle.y1 and parts[1].y1 < middle.y0  # above and below, not across
    _, task = load("dual_nicol")
    svg = render_plan_pictures(plan, task, tmp_path)["gantt.svg"]
    assert svg_fill(svg, "a0") == svg_fill(svg, "a0-2") == JOINT_FILL
    root = ET.parse(svg).getroot()
    assert root.find(f".//{SVG_NS}g[@id='a0-joined']") is not None
    assert svg_texts(svg).count("co_hold") == 2  # named in both of its lanes


# --- the pictures ----------------------------------------------------------------------


@pytest.mark.parametrize("name", ["three_arm", "dual_nicol"])
def test_gantt_has_a_named_lane_and_a_colour_per_hand(name, tmp_path):
    plan, task = load(name)
    written = render_plan_pictures(plan, task, tmp_path)
    texts = svg_texts(written["gantt.svg"])
    for hand in task.scene.robot_cell.hands:
        assert hand.name.upper() in texts
        assert hand.label in " ".join(texts)  # under the name, wrapped onto lines
    for n, action in enumerate(plan.actions):
        fill = JOINT_FILL if len(action.hands) > 1 else hand_colours(plan.hands)[action.hands[0]][0]
        assert svg_fill(written["gantt.svg"], f"a{n}") == fill
        assert svg_fill(written["plan.svg"], f"a{n}") == fill
    px = pixels(written["gantt.png"])
    assert count(px, (255, 255, 255)) < 0.9 * len(px)  # not blank
    for fill, _ in hand_colours(plan.hands).values():
        assert count(px, rgb(fill)) > 1000, fill  # every hand's boxes show


def test_dot_colours_each_hand_apart():
    plan, _ = load("dual_nicol")
    from llmmap.render.graph import plan_dot

    fills = dict(re.findall(r'^\s*a(\d+) \[label=.*fillcolor="([^"]+)"', plan_dot(plan), re.M))
    colours = hand_colours(plan.hands)
    for n, action in enumerate(plan.actions):
        expected = JOINT_FILL if len(action.hands) > 1 else colours[action.hands[0]][0]
        assert fills[str(n)] == expected
    assert len({fills[str(n)] for n in range(len(plan.actions))}) == 5  # 4 hands and joint


def test_three_arm_scene_is_shaded_by_its_own_cell_not_nicols(tmp_path):
    _, task = load("three_arm")
    cell = task.scene.robot_cell
    png = render_scene(task.scene, tmp_path / "scene.png")
    px = pixels(png)
    colours = hand_colours(cell.hand_names)
    for hand in cell.hand_names:
        assert count(px, on_white(colours[hand][0]), tolerance=2) > 5000, hand
    # No area is reached by all three hands: NICOL's purple overlap must not be there.
    assert count(px, on_white(JOINT_FILL), tolerance=2) == 0
    texts = svg_texts(render_scene(task.scene, tmp_path / "scene.svg"))
    for caption in ("LEFT area", "MIDDLE area", "RIGHT area", "LEFT + MIDDLE", "MIDDLE + RIGHT"):
        assert caption in texts
    assert set(cell.area_names) <= set(texts)  # the PDDL names the plans use
    assert "overlap area" not in " ".join(texts)
    # A box on the left middle line is named with the area the recognizer puts it in.
    assert "yellow_block [left_overlap_area]" in texts


def test_dual_nicol_scene_names_each_hand_and_its_mount(tmp_path):
    _, task = load("dual_nicol")
    texts = svg_texts(render_scene(task.scene, tmp_path / "scene.svg"))
    for hand in task.scene.robot_cell.hands:
        assert f"{hand.name}: {hand.label}" in texts  # the legend
        assert f"{hand.name}_origin" in texts  # its mount, where it rests
    assert "overlap" in texts and "RIGHT1 + LEFT2" in texts
    assert "robot cell dual-nicol" in texts


def test_a_mount_without_a_resting_point_is_drawn_with_the_hands_name(tmp_path):
    _, task = load("three_arm")
    scene = task.scene.model_copy(
        update={"points": tuple(p for p in task.scene.points if p.kind != "hand_origin")}
    )
    texts = svg_texts(render_scene(scene, tmp_path / "scene.svg"))
    assert {"left", "middle", "right"} <= set(texts)


def test_the_scene_grows_with_its_table(tmp_path):
    from tests.render.test_pictures import png_size

    _, task = load("dual_nicol")
    nicol_scene = Scene(objects=(), points=(), human=task.scene.human)
    wide = png_size(render_scene(task.scene, tmp_path / "wide.png"))
    assert task.scene.table.y_max - task.scene.table.y_min > 2.5
    assert wide[0] > 1.5 * png_size(render_scene(nicol_scene, tmp_path / "nicol.png"))[0]


def test_nicol_areas_keep_their_captions_and_colours():
    cell = nicol_cell()
    fills = {h: fill for h, (fill, _) in hand_colours(cell.hand_names).items()}
    captions = [area_caption(cell, a) for a in cell.area_names]
    assert captions == ["LEFT area", "overlap", "RIGHT area"]
    shades = [area_fills(cell, a, fills) for a in cell.area_names]
    assert shades == [[HAND_FILL["left"]], [JOINT_FILL], [HAND_FILL["right"]]]


# --- the terminal table ----------------------------------------------------------------


def table_text(plan: ParallelPlan, spoken: dict[str, str] | None = None) -> list[str]:
    console = Console(record=True, width=250, color_system=None)
    console.print(steps_table(plan, spoken))
    return console.export_text().splitlines()


def columns(line: str) -> list[str]:
    return [c.strip() for c in re.split(r"[│┃]", line)[1:-1]]


def test_the_table_has_a_column_per_hand_and_joint_skills_in_their_hands_columns():
    plan, task = load("dual_nicol")
    spoken = {h.name: h.label for h in task.scene.robot_cell.hands}
    lines = table_text(plan, spoken)
    names, said = (columns(line) for line in lines[2:4])
    assert names[1:] == ["LEFT1", "RIGHT1", "LEFT2", "RIGHT2"] and "step" in names + said
    assert said[1] == "the left robot's left hand"
    row10 = columns(next(line for line in lines if columns(line)[:1] == ["10"]))
    joint = "co_hold(bowl, bowl_spot, middle_area) (right1 + left2)"
    assert row10[2] == row10[3] == joint
    assert row10[1] == "" and row10[4].startswith("grasp(right2, red_block")


def test_a_three_hand_table_keeps_idle_hands_empty():
    plan, _ = load("three_arm")
    lines = table_text(plan)
    row4 = columns(next(line for line in lines if columns(line)[:1] == ["4"]))
    assert row4[1] == "" and row4[3] == "" and row4[2].startswith("grasp(middle, apple")


def test_lanes_follow_the_cell_whatever_order_a_plan_file_lists_its_hands(tmp_path):
    plan, task = load("dual_nicol")
    shuffled = plan.model_copy(update={"hands": ("right2", "left1", "left2", "right1")})
    svg = render_plan_pictures(shuffled, task, tmp_path)["gantt.svg"]
    texts = svg_texts(svg)
    lanes = [t for t in texts if t in ("LEFT1", "RIGHT1", "LEFT2", "RIGHT2")]
    assert lanes == ["LEFT1", "RIGHT1", "LEFT2", "RIGHT2"]  # top to bottom
    assert in_cell_order(shuffled, ("a", "b")) == shuffled  # not this cell's hands: as listed


def row_of_arms(n: int) -> Cell:
    """n arms in a row, each reaching its own area and the one to its right."""
    areas = tuple(CellArea(name=f"area_{i}", label=f"area {i}") for i in range(n))
    width = 2.0 / n
    lines = tuple(
        CellLine(name=f"line {i}", y=1.0 - width * (i + 1), u=100.0 + 40 * i) for i in range(n - 1)
    )
    hands = tuple(
        CellHand(
            name=f"arm{i}",
            mount=Position(x=0.3, y=1.0 - width * (i + 0.5), z=1.05),
            home=f"area_{i}",
            reaches=(f"area_{i}", f"area_{min(i + 1, n - 1)}") if i < n - 1 else (f"area_{i}",),
        )
        for i in range(n)
    )
    return Cell(name=f"row-{n}", areas=areas, lines=lines, hands=hands)


@pytest.mark.parametrize("n", [1, 10])
def test_any_number_of_arms_is_drawn(n, tmp_path):
    cell = row_of_arms(n)
    scene = Scene(
        table=Table(y_min=-1.0, y_max=1.0),
        cell=cell,
        objects=(
            SceneObject(name="b", kind="block", color="red", position=Position(x=0.6, y=0.0)),
        ),
        points=(),
        human=Human(position=Position(x=1.2, y=0.0)),
    )
    steps = tuple(
        (PlanAction(action="grasp", args=(h, "b", "b_spot", cell.hands[i].home), hands=(h,)),)
        for i, h in enumerate(cell.hand_names)
    )
    plan = ParallelPlan(hands=cell.hand_names, makespan=n, steps=steps)
    task = Task(family="custom", scene=scene, instruction="pick it up", goal_pddl="(and)")
    written = render_plan_pictures(plan, task, tmp_path)
    texts = svg_texts(written["gantt.svg"])
    assert [t for t in texts if t.startswith("ARM")] == [h.upper() for h in cell.hand_names]
    px = pixels(written["gantt.png"])
    for fill, _ in hand_colours(cell.hand_names).values():
        assert count(px, rgb(fill)) > 500, fill
    scene_px = pixels(written["scene.png"])
    assert count(scene_px, (255, 255, 255)) < 0.9 * len(scene_px)


def test_a_three_arm_plan_from_the_planner_is_drawn_and_tabled_per_hand(tmp_path, capsys):
    from llmmap.cli import main
    from llmmap.scene.model import SceneFile

    _, task = load("three_arm")
    scene = tmp_path / "scene.json"
    scene.write_text(SceneFile.of(task.scene).model_dump_json())
    goal = (
        "(and (on apple bowl) (object_at_point bowl serve_point) "
        "(lifting bowl left) (lifting bowl middle))"
    )
    out = tmp_path / "pictures"
    args = ["plan", "--scene", str(scene), "--goal", goal, "--show", str(out)]
    assert main([*args, "--json", str(tmp_path / "plan.json")]) == 0
    printed = capsys.readouterr().out
    assert "LEFT" in printed and "MIDDLE" in printed and "RIGHT" in printed
    assert "(left + middle)" in printed  # the joint skills, in both of their hands' columns
    plan = read_plan(tmp_path / "plan.json")
    assert plan.hands == ("left", "middle", "right")
    joint = [b for b in plan_boxes(plan) if b.joint]
    assert joint and all(b.lanes == (0, 1) for b in joint)
    texts = svg_texts(out / "gantt.svg")
    assert [t for t in texts if t in ("LEFT", "MIDDLE", "RIGHT")] == ["LEFT", "MIDDLE", "RIGHT"]
    assert count(pixels(out / "gantt.png"), rgb(JOINT_FILL)) > 1000
