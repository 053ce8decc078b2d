"""The built-in reader on cells other than NICOL: hands by name, label and robot, areas by
position and label, "both hands" as the pair that can, and one-line refusals that name the
candidates.

Scenes (areas as the recognizer finds them):
- dual-nicol (hands left1 right1 | left2 right2; areas left_area, left_overlap_area,
  middle_area, right_overlap_area, right_area): red block and apple left, blue block left
  overlap, green block, yellow cup and the bowl (bulky) middle, blue cup (water) right
  overlap, yellow block right; tray and serve point middle, store point (brown box) right
- three-arm (hands left middle right; the same five areas): red block and banana left, blue
  block left overlap, blue cup (water) and the bowl middle, yellow cup right overlap, green
  block right; tray left overlap, serve point right overlap
"""

import pytest

from llmmap.errors import TranslationError
from llmmap.problem.reader import translate_goal
from llmmap.scene.cells import shipped_cell
from llmmap.scene.model import (
    Cell,
    CellArea,
    CellHand,
    CellLine,
    Human,
    PointKind,
    Position,
    Scene,
    SceneObject,
    ScenePoint,
)
from llmmap.tasks.registry import generate
from tests.problem.test_reader import goal


def thing(name: str, kind: str, y: float, **affords) -> SceneObject:
    colour = name.split("_")[0] if "_" in name else None
    position = Position(x=0.55, y=y, z=0.83)
    return SceneObject(name=name, kind=kind, color=colour, position=position, **affords)


def point(name: str, kind: PointKind, label: str, y: float, **more) -> ScenePoint:
    return ScenePoint(name=name, kind=kind, label=label, position=Position(x=0.85, y=y), **more)


BOWL = {"graspable": False, "bulky": True, "container": True}
CUP = {"container": True}


def on_cell(name: str, objects, points, human_y: float) -> Scene:
    shipped = shipped_cell(name)
    human = Human(position=Position(x=1.25, y=human_y, z=1.1))
    return Scene(
        objects=objects, points=points, human=human, cell=shipped.cell, table=shipped.table
    )


SERVE = "the serve point in front of the person"
SCENES = {
    "nicol": generate("servefruit", 2).scene,
    "dual": on_cell(
        "dual-nicol",
        (
            thing("red_block", "block", 1.0),
            thing("apple", "fruit", 1.1),
            thing("blue_block", "block", 0.6),
            thing("green_block", "block", 0.0),
            thing("yellow_cup", "cup", 0.15, **CUP),
            thing("bowl", "bowl", -0.15, **BOWL),
            thing("blue_cup", "cup", -0.6, has_water=True, **CUP),
            thing("yellow_block", "block", -1.0),
        ),
        (
            point("tray", PointKind.TRAY, "the tray", 0.0),
            point("serve_point", PointKind.SERVE, SERVE, 0.05, releasable=False),
            point("store_point", PointKind.STORE, "the store point on the brown box", -1.05),
        ),
        human_y=0.05,
    ),
    "three": on_cell(
        "three-arm",
        (
            thing("red_block", "block", 0.7),
            thing("banana", "fruit", 0.65),
            thing("blue_block", "block", 0.3),
            thing("blue_cup", "cup", 0.0, has_water=True, **CUP),
            thing("bowl", "bowl", 0.05, **BOWL),
            thing("yellow_cup", "cup", -0.3, **CUP),
            thing("green_block", "block", -0.7),
        ),
        (
            point("tray", PointKind.TRAY, "the tray", 0.3),
            point("serve_point", PointKind.SERVE, SERVE, -0.3, releasable=False),
        ),
        human_y=-0.3,
    ),
}


def read(scene: str, text: str) -> list:
    return sorted(translate_goal(SCENES[scene], text))


CASES = [
    # one hand, by label, by the end of a label, by name
    ("dual", "pick up the red block with the left robot's left hand", "(lifting red_block left1)"),
    ("dual", "the right robot's left hand holds the green block", "(lifting green_block left2)"),
    ("dual", "lift the blue block with hand right1", "(lifting blue_block right1)"),
    ("dual", "hold the apple with left1", "(lifting apple left1)"),
    ("dual", "grab the blue cup using the left2 arm", "(lifting blue_cup left2)"),
    ("three", "lift the blue block with the middle arm", "(lifting blue_block middle)"),
    ("three", "hold the green block in your right hand", "(lifting green_block right)"),
    ("three", "keep the banana in the left hand", "(lifting banana left)"),
    # two hands, named
    (
        "dual",
        "lift the bowl with the right robot's hands",
        "(lifting bowl left2) (lifting bowl right2)",
    ),
    (
        "dual",
        "lift the bowl with both hands of the left robot",
        "(lifting bowl left1) (lifting bowl right1)",
    ),
    ("dual", "hold the bowl with the left robot", "(lifting bowl left1) (lifting bowl right1)"),
    (
        "three",
        "lift the bowl with the left and middle arms",
        "(lifting bowl left) (lifting bowl middle)",
    ),
    (
        "three",
        "lift the bowl with the middle arm and the right arm",
        "(lifting bowl middle) (lifting bowl right)",
    ),
    ("dual", "the left robot should hold the bowl", "(lifting bowl left1) (lifting bowl right1)"),
    ("dual", "have the right robot lift the bowl", "(lifting bowl left2) (lifting bowl right2)"),
    (
        "dual",
        "hold the green block with hands right1 and left2",
        "(lifting green_block right1) (lifting green_block left2)",
    ),
    (
        "nicol",
        "lift the bowl with the left and right hands",
        "(lifting bowl left) (lifting bowl right)",
    ),
    # "both hands", and what a bulky thing takes: the pair that can
    ("dual", "lift the bowl with both hands", "(lifting bowl right1) (lifting bowl left2)"),
    (
        "dual",
        "hold the red block with both hands",
        "(lifting red_block left1) (lifting red_block right1)",
    ),
    (
        "three",
        "lift the blue block two handed",
        "(lifting blue_block left) (lifting blue_block middle)",
    ),
    (
        "dual",
        "give the bowl to the person",
        "(object_at_point bowl serve_point) (lifting bowl right1) (lifting bowl left2)",
    ),
    (
        "three",
        "serve the bowl to the human",
        "(object_at_point bowl serve_point) (lifting bowl middle) (lifting bowl right)",
    ),
    # no hand named: the first hand in the cell's order that reaches the thing
    ("dual", "hold the yellow block", "(lifting yellow_block right2)"),
    ("dual", "pick up the block in the left overlap area", "(lifting blue_block left1)"),
    ("three", "lift the blue cup", "(lifting blue_cup middle)"),
    (
        "three",
        "pick up the blue block and the banana, one in each hand",
        "(lifting blue_block middle) (lifting banana left)",
    ),
    # areas by label and by position
    ("dual", "push the bowl to the right overlap area", "(object_at_area bowl right_overlap_area)"),
    (
        "dual",
        "move the red block to the middle area",
        "(object_at_area red_block middle_area) (is_free red_block)",
    ),
    (
        "three",
        "move the red block to the middle",
        "(object_at_area red_block middle_area) (is_free red_block)",
    ),
    ("dual", "put the apple on the right", "(object_at_area apple right_area) (is_free apple)"),
    ("dual", "slide the bowl leftwards", "(object_at_area bowl left_area)"),
    (
        "dual",
        "move the red block to the other side",
        "(object_at_area red_block right_area) (is_free red_block)",
    ),
    # a side covers the areas on that side of the centre; a label only its area
    ("dual", "pick up the cup on the right", "(lifting blue_cup left2)"),
    (
        "dual",
        "put the block in the middle on the tray",
        "(object_at_point green_block tray) (is_free green_block)",
    ),
    (
        "three",
        "put the block in the left area on the green block",
        "(on red_block green_block) (is_free red_block)",
    ),
    (
        "three",
        "put the cup in the right overlap area on the tray",
        "(object_at_point yellow_cup tray) (is_free yellow_cup)",
    ),
]


@pytest.mark.parametrize(("scene", "text", "expected"), CASES)
def test_the_reader_reads_hands_and_areas_of_the_cell(scene, text, expected):
    assert read(scene, text) == goal(expected)


REFUSED = [
    # one hand said that fits two: both are named, with their labels
    (
        "dual",
        "hold the green block with the left hand",
        "left1 (the left robot's left hand) or left2",
    ),
    (
        "dual",
        "pick up the apple in your right hand",
        "right1 (the left robot's right hand) or right2",
    ),
    # both hands where two pairs can: the pairs are named
    (
        "three",
        "lift the bowl with both hands",
        "left (the left arm) and middle (the middle arm) or middle (the middle arm) and right",
    ),
    # a hand or an area the cell does not have
    ("dual", "lift the yellow cup with the middle hand", "no such hand; its hands are left1 ("),
    (
        "dual",
        "push the bowl to the overlap area",
        "could mean left_overlap_area or right_overlap_area",
    ),
    ("three", "put the block on the left on the tray", "could mean red_block or blue_block"),
    ("dual", "put the cup on the left on the tray", "the scene's cups are"),
    ("three", "move the blue cup to the other side", "say which side"),
]


@pytest.mark.parametrize(("scene", "text", "message"), REFUSED)
def test_an_ambiguous_or_missing_hand_or_area_is_one_line_naming_the_candidates(
    scene, text, message
):
    with pytest.raises(TranslationError) as refused:
        translate_goal(SCENES[scene], text)
    assert message in str(refused.value)
    assert "\n" not in str(refused.value)


def two_hand_cell(names: tuple[str, str]) -> Cell:
    areas = ("a_area", "shared_area", "b_area")
    return Cell(
        name="custom",
        areas=tuple(CellArea(name=a, label=f"the {a.split('_')[0]} area") for a in areas),
        lines=(CellLine(name="l1", y=0.2, u=280), CellLine(name="l2", y=-0.2, u=360)),
        hands=tuple(
            CellHand(
                name=n, mount=Position(x=0.3, y=y, z=1.05), home=home, reaches=(home, areas[1])
            )
            for n, y, home in zip(names, (0.45, -0.45), (areas[0], areas[2]), strict=True)
        ),
    )


def test_a_cell_of_two_hands_with_other_names_lifts_with_both_of_them():
    scene = Scene(
        objects=(thing("bowl", "bowl", 0.5, **BOWL), thing("red_block", "block", -0.5)),
        points=(),
        human=Human(position=Position(x=1.25, y=0.0, z=1.1)),
        cell=two_hand_cell(("port", "starboard")),
    )
    assert sorted(translate_goal(scene, "lift the bowl")) == goal(
        "(lifting bowl port) (lifting bowl starboard)"
    )
    assert sorted(translate_goal(scene, "hold the red block")) == goal(
        "(lifting red_block starboard)"
    )
    assert sorted(translate_goal(scene, "hold the red block with the port hand")) == goal(
        "(lifting red_block port)"
    )
    assert sorted(translate_goal(scene, "move the red block to the shared area")) == goal(
        "(object_at_area red_block shared_area) (is_free red_block)"
    )
