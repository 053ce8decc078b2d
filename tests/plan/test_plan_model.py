import json
from pathlib import Path

from llmmap.plan.model import ParallelPlan

FIXTURES = Path(__file__).parent.parent / "fixtures"
RENDER_FIXTURES = Path(__file__).parent.parent / "render" / "fixtures"


def without_hands(path: Path) -> dict:
    data = json.loads(path.read_text())
    del data["hands"]
    return data


def test_a_nicol_plan_without_hands_has_left_and_right():
    plan = ParallelPlan(**without_hands(FIXTURES / "handover_two_blocks.plan.json"))
    assert plan.hands == ("left", "right")
    assert ParallelPlan(makespan=0, steps=()).hands == ("left", "right")


def test_a_plan_without_hands_on_another_cell_has_the_hands_its_actions_name():
    plan = ParallelPlan(**without_hands(RENDER_FIXTURES / "dual_nicol.plan.json"))
    assert plan.hands == ("left1", "right2", "right1", "left2")  # as they first act


def test_hands_given_are_kept_as_given():
    data = json.loads((RENDER_FIXTURES / "three_arm.plan.json").read_text())
    assert ParallelPlan(**data).hands == ("left", "middle", "right")
    assert ParallelPlan(**{**data, "hands": ["right", "left", "middle"]}).hands[0] == "right"
