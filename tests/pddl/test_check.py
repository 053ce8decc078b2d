from dataclasses import replace

import pytest

from llmmap.errors import PddlError
from llmmap.pddl.check import check_problem, problem_errors
from llmmap.pddl.model import Atom


def test_a_good_problem_has_no_errors(domain, handover_problem):
    assert problem_errors(domain, handover_problem) == []


@pytest.mark.parametrize(
    ("atom", "message"),
    [
        (Atom("stacked", ("b2", "b1")), "unknown predicate 'stacked'"),
        (Atom("on", ("b2",)), "on takes 2 arguments, got 1"),
        (Atom("on", ("b2", "b9")), "unknown object 'b9'"),
        (Atom("lifting", ("b1", "tray")), "'tray' has type point, lifting needs type hand"),
        # `object` is listed beside hand, area and point, so a hand is not an object.
        (Atom("on", ("left", "b1")), "'left' has type hand, on needs type object"),
    ],
)
def test_goal_errors_are_named(domain, handover_problem, atom, message):
    bad = replace(handover_problem, goal=(*handover_problem.goal, atom))
    errors = problem_errors(domain, bad)
    assert any(message in e for e in errors), errors
    with pytest.raises(PddlError, match="does not fit the domain"):
        check_problem(domain, bad)


def test_unknown_type_and_constant_clash(domain, handover_problem):
    bad = replace(handover_problem, objects={**handover_problem.objects, "cup": "mug"})
    errors = problem_errors(domain, bad)
    assert any("unknown type 'mug'" in e for e in errors)
    # The bimanual domain has no constants (hands are objects); a domain with one does.
    with_constant = replace(domain, constants={"left": "hand"})
    errors = problem_errors(with_constant, handover_problem)
    assert any("'left' is already a constant" in e for e in errors)
