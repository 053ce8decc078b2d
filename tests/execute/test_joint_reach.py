"""Rule joint-reach: a joint skill by two hands that cannot both reach the object's area."""

from llmmap.cli import main
from llmmap.execute.executor import execute_problem
from llmmap.formats import write_json_model
from llmmap.pddl.model import Atom
from llmmap.pddl.parser import parse_problem
from llmmap.pipeline import custom_task
from llmmap.plan.model import ParallelPlan, PlanAction
from llmmap.scene.cells import shipped_cell
from llmmap.scene.model import Human, Position, Scene, SceneObject
from tests.conftest import FIXTURES


def three_arm_bowl_task():
    """A bowl in left_overlap_area of the three-arm cell: the left and middle hands reach it."""
    cell = shipped_cell("three-arm")
    bowl = SceneObject(
        name="bowl", kind="bowl", position=Position(x=0.6, y=0.3), bulky=True, container=True
    )
    scene = Scene(
        table=cell.table,
        cell=cell.cell,
        objects=(bowl.model_copy(update={"graspable": False}),),
        points=(),
        human=Human(position=Position(x=1.25, y=0.3)),
    )
    goal = (Atom("lifting", ("bowl", "left")), Atom("lifting", ("bowl", "middle")))
    return custom_task(scene, "lift the bowl with the left and middle arms", goal)


BOWL = parse_problem((FIXTURES / "three_hands_bowl.pddl").read_text())


def hold_plan(*hands):
    args = (*hands, "bowl", "bowl_spot", "left_overlap_area")
    step = (PlanAction(action="co_hold", args=args, hands=hands),)
    return ParallelPlan(hands=("left", "middle", "right"), makespan=1, steps=(step,))


def test_validate_names_the_joint_reach_rule(tmp_path, capsys):
    task, plan = tmp_path / "task.json", tmp_path / "plan.json"
    write_json_model(task, three_arm_bowl_task())
    write_json_model(plan, hold_plan("middle", "right"))
    assert main(["validate", str(task), str(plan)]) == 1
    out = capsys.readouterr().out
    assert "(rule joint-reach)" in out
    assert "the middle and right hands cannot both reach left_overlap_area" in out
    write_json_model(plan, hold_plan("left", "middle"))
    assert main(["validate", str(task), str(plan)]) == 0


def test_a_joint_skill_by_hands_that_cannot_both_reach_is_rejected_by_name(domain):
    # The bowl lies in left_overlap_area: the left and middle hands reach it, the right not.
    failure = execute_problem(domain, BOWL, hold_plan("left", "right")).failure
    assert failure.rule == "joint-reach" and failure.hand == "left and right"
    assert "cannot both reach left_overlap_area" in failure.reason
    assert "right reaches right_area, right_overlap_area" in failure.reason
    assert failure.unmet == ("(arm_access right left_overlap_area)",)
    # Two hands that both reach it pass this rule (and then miss only the goal).
    assert execute_problem(domain, BOWL, hold_plan("left", "middle")).failure.rule == "goal"
