import re

import pytest

from llmmap.domain import domain_text
from llmmap.errors import PddlError
from llmmap.pddl.model import Atom
from llmmap.pddl.parser import parse_domain, parse_goal, parse_problem
from llmmap.pddl.writer import problem_to_pddl

from ..conftest import FIXTURES


def test_domain_has_the_papers_predicates_and_skills(domain):
    table_one = {
        "control",
        "available",
        "is_graspable",
        "is_free",
        "is_releasable",
        "is_accessible",
        "arm_at",
        "arm_access",
        "lifting",
        "object_at_area",
        "object_at_point",
        "point_at",
    }
    table_two = {
        "grasp",
        "move_to",
        "release",
        "push",
        "pour",
        "move_above",
        "place",
        "co_hold",
        "co_move_to",
    }
    assert table_one <= set(domain.predicates)
    assert table_two <= set(domain.actions)
    assert {"hand", "area", "point", "object"} <= set(domain.types)
    assert domain.constants == {}  # hands are objects of the problem, as many as the cell has
    assert [p.type for p in domain.predicates["partners"].params] == ["hand", "hand"]
    for joint in ("co_hold", "co_move_to"):
        params = domain.actions[joint].params
        assert [p.type for p in params[:2]] == ["hand", "hand"]


def test_problem_round_trips_through_the_writer(handover_problem):
    again = parse_problem(problem_to_pddl(handover_problem))
    assert again.objects == handover_problem.objects
    assert again.init == handover_problem.init
    assert again.goal == handover_problem.goal


def test_comments_and_case_are_ignored():
    goal = parse_goal("; the goal\n(AND (On b2 b1) ; stacked\n (is_free b2))")
    assert goal == (Atom("on", ("b2", "b1")), Atom("is_free", ("b2",)))


@pytest.mark.parametrize(
    ("text", "message"),
    [
        (
            "(define (problem p) (:domain bimanual) (:init (a)) (:goal (and (a)))",
            "line 1: '(' is never",
        ),
        ("(define (problem p))\n)", "line 2: text after the end"),
        ("", "empty text"),
        ("Here is the problem: (define (problem p))", "expected '(' but found 'Here'"),
        ("(define (problem p) (:domain bimanual) (:goal (and (a))))", "missing (:init"),
        (
            "(define (problem p) (:domain bimanual) (:init) (:goal (or (a) (b))))",
            "'or' is not supported",
        ),
        (
            "(define (problem p) (:domain bimanual) (:objects a - ) (:init) (:goal (x)))",
            "without a type",
        ),
    ],
)
def test_malformed_problems_name_what_is_wrong(text, message):
    with pytest.raises(PddlError, match=re.escape(message)):
        parse_problem(text)


def test_the_shipped_domain_parses_again_from_text():
    assert parse_domain(domain_text()).actions.keys() == parse_domain(domain_text()).actions.keys()
    assert (FIXTURES / "handover_two_blocks.pddl").exists()


def test_every_paper_instance_reads_under_the_strict_reader(domain):
    from llmmap.pddl.check import check_problem
    from llmmap.pipeline import problem_name
    from llmmap.problem.writer import get_writer
    from llmmap.tasks.registry import PAPER_FAMILIES, generate

    writer = get_writer("builtin")
    count = 0
    for family in PAPER_FAMILIES:
        for seed in range(20):
            task = generate(family, seed)
            written = writer.write(task.scene, task.instruction, problem_name(task))
            again = parse_problem(problem_to_pddl(written), domain)  # every name checked
            check_problem(domain, again)
            assert (again.init, again.goal) == (written.init, written.goal)
            count += 1
    assert count == 80
