from dataclasses import replace

from llmmap.pddl.grounding import ground
from llmmap.pddl.model import Atom


def test_grounding_keeps_only_reachable_and_typed_actions(domain, handover_problem):
    task = ground(domain, handover_problem)
    labels = {str(a) for a in task.actions}
    assert "(grasp left b1 b1_spot left_area)" in labels
    # The right hand cannot reach the left area, so it never grasps b1 where it lies.
    assert "(grasp right b1 b1_spot left_area)" not in labels
    # A point's area is fixed, so a move never starts from a point in another area.
    assert not any(
        a.name == "move_to" and a.args[2] == "b1_spot" and a.args[3] != "left_area"
        for a in task.actions
    )
    assert task.hands == ("left", "right")


def test_hands_of_single_and_joint_skills(domain, handover_problem):
    with_bulky = replace(handover_problem, init=handover_problem.init | {Atom("is_bulky", ("b2",))})
    task = ground(domain, with_bulky)
    by_name = {}
    for a in task.actions:
        by_name.setdefault(a.name, set()).add(a.hands)
    assert by_name["grasp"] == {("left",), ("right",)}
    assert by_name["co_hold"] == {("left", "right")}
