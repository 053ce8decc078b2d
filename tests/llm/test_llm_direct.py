import json

import pytest

from llmmap.execute.ground_truth import validate
from llmmap.llm.base import ConstraintKind
from llmmap.llm.mock import MockModel
from llmmap.plan.llm_direct import LlmDirectPlanner
from llmmap.problem.repair import RepairFailed, Stage
from llmmap.tasks.registry import generate

TASK = generate("servewater", 0)


def action(name, **args):
    return {"action": name, **args}


# blue and yellow cups both start in the left area; the store point is there too.
PLAN = [
    [
        action("grasp", h="left", o="blue_cup", p="blue_cup_spot", a="left_area"),
    ],
    [
        action("pour", h="left", o1="blue_cup", o2="yellow_cup", a="left_area"),
    ],
    [
        action(
            "move_to",
            h="left",
            o="blue_cup",
            **{"from": "blue_cup_spot", "froma": "left_area", "to": "store_point"},
            toa="left_area",
        )
    ],
    [action("release", h="left", o="blue_cup", p="store_point", a="left_area")],
    [action("grasp", h="left", o="yellow_cup", p="yellow_cup_spot", a="left_area")],
    [
        action(
            "move_to",
            h="left",
            o="yellow_cup",
            **{"from": "yellow_cup_spot", "froma": "left_area", "to": "serve_point"},
            toa="overlap_area",
        )
    ],
]


def plan_with(*answers, **kw):
    model = MockModel(answers, **kw.pop("model_kw", {}))
    return model, LlmDirectPlanner(model, **kw).plan(TASK.scene, TASK.instruction)


def test_a_json_plan_becomes_a_parallel_plan_the_executor_accepts():
    _, run = plan_with("Plan:\n```json\n" + json.dumps({"steps": PLAN}) + "\n```")
    assert run.plan.makespan == len(PLAN)
    assert run.plan.steps[0][0].hands == ("left",)
    assert run.plan.stats.planner.startswith("llm-direct:")
    assert validate(TASK, run.plan).success


def test_the_prompt_shows_domain_examples_and_the_json_format():
    model, _ = plan_with(json.dumps({"steps": PLAN}))
    prompt = model.requests[0].messages[1].content
    assert "(:action co_hold" in prompt and '{"steps": [[{"action": "grasp"' in prompt
    assert model.requests[0].constraint is None


def test_a_json_backend_gets_a_plan_schema_of_this_scene():
    model, _ = plan_with(json.dumps({"steps": PLAN}), model_kw={"constraints": ["json"]})
    constraint = model.requests[0].constraint
    assert constraint.kind == ConstraintKind.JSON
    assert "yellow_cup_spot" in constraint.spec and "purple_block" not in constraint.spec


@pytest.mark.parametrize(
    ("answer", "message"),
    [
        ("first grasp the cup, then pour", "no JSON object"),
        ('{"plan": []}', 'no "steps" field'),
        ('{"steps": [[{"action": "teleport"}]]}', r"steps\[0\]\[0\]: unknown action 'teleport'"),
        (
            '{"steps": [[{"action": "grasp", "h": "left", "o": "cup9", "p": "x", "a": "y"}]]}',
            r"steps\[0\]\[0\]: .*unknown object 'cup9'",
        ),
        ('{"steps": [[{"action": "grasp", "h": "left"}]]}', "grasp lacks 'o', 'p', 'a'"),
    ],
)
def test_malformed_plans_are_clear_errors_without_repair(answer, message):
    with pytest.raises(RepairFailed, match=message) as failure:
        plan_with(answer)
    assert len(failure.value.attempts) == 1  # the paper's baseline gets no second chance


def test_an_optional_bounded_repair_sends_the_error_back():
    model, run = plan_with(
        '{"steps": [[{"action": "teleport"}]]}', json.dumps({"steps": PLAN}), max_repairs=1
    )
    assert [a.stage for a in run.attempts] == [Stage.ANSWER, Stage.DONE]
    assert "unknown action 'teleport'" in model.requests[1].messages[-1].content


FRUIT = generate("servefruit", 3)  # a bowl that only two hands lift
OLD_JOINT = [
    # The old domain's joint skills named no hands: both were its constants left and right.
    [action("co_hold", o="bowl", p="bowl_spot", a="left_area")],
    [
        {
            "action": "co_move_to",
            "args": ["bowl", "bowl_spot", "left_area", "serve_point", "overlap_area"],
        }
    ],
]


def test_a_joint_skill_in_the_old_form_gets_the_cells_one_pair_of_hands():
    model = MockModel(["```json\n" + json.dumps({"steps": OLD_JOINT}) + "\n```"])
    run = LlmDirectPlanner(model).plan(FRUIT.scene, FRUIT.instruction)
    hold, carry = (step[0] for step in run.plan.steps)
    assert hold.args == ("left", "right", "bowl", "bowl_spot", "left_area")
    assert carry.args[:3] == ("left", "right", "bowl") and carry.hands == ("left", "right")


def test_a_joint_skill_in_the_old_form_is_refused_where_the_cell_has_more_pairs():
    from llmmap.scene.cells import three_arm_cell

    scene = FRUIT.scene.model_copy(update={"cell": three_arm_cell()})
    model = MockModel(["```json\n" + json.dumps({"steps": OLD_JOINT[:1]}) + "\n```"])
    with pytest.raises(RepairFailed, match="co_hold lacks 'h1', 'h2'"):
        LlmDirectPlanner(model).plan(scene, FRUIT.instruction)
