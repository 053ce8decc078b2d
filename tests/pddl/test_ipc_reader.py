"""The reader on real PDDL: Fast Downward's tokens, undeclared names, `either`, action costs,
and every IPC file of the shared benchmarks read unchanged."""

import re
from pathlib import Path

import pytest

from llmmap.errors import PddlError
from llmmap.pddl.check import check_problem
from llmmap.pddl.costs import action_costs
from llmmap.pddl.grounding import ground
from llmmap.pddl.model import Atom
from llmmap.pddl.parser import parse_domain, parse_problem

from ..conftest import IPC_DIR as IPC
from ..conftest import needs_ipc

FIXTURES = Path(__file__).parent / "fixtures"


def _read(name: str):
    domain = parse_domain((FIXTURES / f"{name}_domain.pddl").read_text())
    return domain, parse_problem((FIXTURES / f"{name}_problem.pddl").read_text(), domain)


def test_a_question_mark_starts_a_variable_without_a_space():
    domain, _ = _read("nospace")
    refuel = domain.actions["refuel"]
    assert refuel.precondition == (Atom("at", ("?a", "?c")),)
    assert refuel.add == (Atom("fuelled", ("?a",)),)


DOMAIN = (FIXTURES / "nospace_domain.pddl").read_text()


@pytest.mark.parametrize(
    ("old", "new", "message"),
    [
        ("(fuelled ?a)))", "(fueled ?a)))", "line 13, column 55: undeclared predicate 'fueled'"),
        ("?from ?to - city", "?from ?to - town", "undeclared type 'town'"),
        ("(at ?a ?to)", "(at ?a ?dest)", "undeclared variable '?dest'"),
        ("(at ?a ?to)", "(at ?a paris)", "'paris' is not a constant of the domain"),
        ("(at ?a ?to)", "(at ?a)", "at takes 2 arguments, got 1"),
        ("(fuelled ?a))\n", "(not (fuelled ?a)))\n", "needs :negative-preconditions"),
        ("(fuelled ?a))\n", "(not (= ?from ?to)))\n", "needs :negative-preconditions"),
        ("(fuelled ?a))\n", "(= ?from ?to))\n", "needs :equality"),
        ("(not (fuelled ?a))", "(decrease (fuel ?a) 1)", "numeric effects are not supported"),
    ],
)
def test_an_undeclared_or_unsupported_name_is_one_line_naming_where(old, new, message):
    assert DOMAIN.count(old) == 1
    with pytest.raises(PddlError, match=re.escape(message)) as error:
        parse_domain(DOMAIN.replace(old, new))
    assert "\n" not in str(error.value) and re.search(r"line \d+, column \d+", str(error.value))


@pytest.mark.parametrize(
    ("old", "new", "message"),
    [
        ("(at plane a)", "(at plane x)", "line 4, column 20: 'x' is not an object"),
        ("(at plane a)", "(parked plane a)", "undeclared predicate 'parked'"),
        ("plane - aircraft", "plane - jet", "undeclared type 'jet'"),
        ("(at plane a)", "(at a plane)", "column 14: 'a' has type city, at needs type aircraft"),
        ("(:domain nospace)", "(:domain other)", "the problem is for domain 'other'"),
    ],
)
def test_a_problem_naming_what_its_domain_lacks_is_refused(old, new, message):
    domain, _ = _read("nospace")
    text = (FIXTURES / "nospace_problem.pddl").read_text()
    with pytest.raises(PddlError, match=re.escape(message)):
        parse_problem(text.replace(old, new), domain)


def test_either_parameters_bind_the_members_types_only():
    domain, problem = _read("either")
    tagged = {a.args[0] for a in ground(domain, problem).actions}
    assert tagged == {"b", "s"}  # the robot is neither a box nor a shelf


@needs_ipc
def test_action_costs_come_from_numbers_and_from_the_initial_values():
    domain = parse_domain((IPC / "elevators-opt08-strips" / "domain.pddl").read_text())
    problem = parse_problem((IPC / "elevators-opt08-strips" / "p01.pddl").read_text(), domain)
    assert problem.minimize_cost and problem.values[Atom("travel-slow", ("n0", "n1"))] == 6
    task = ground(domain, problem)
    costs = dict(zip(task.actions, action_costs(domain, problem, task.actions), strict=True))
    by_name = {(a.name, a.args): c for a, c in costs.items()}
    assert by_name["move-up-slow", ("slow0-0", "n2", "n3")] == 6
    assert by_name["move-up-fast", ("fast0", "n0", "n4")] == 13
    assert by_name["board", ("p1", "slow0-0", "n3", "n0", "n1")] == 0


@needs_ipc
@pytest.mark.parametrize(
    "folder", sorted(p.name for p in IPC.iterdir() if p.is_dir()) if IPC.is_dir() else []
)
def test_every_ipc_file_reads_unchanged(folder):
    domain = parse_domain((IPC / folder / "domain.pddl").read_text())
    problems = sorted(p for p in (IPC / folder).glob("*.pddl") if p.name != "domain.pddl")
    assert problems
    for path in problems:
        check_problem(domain, parse_problem(path.read_text(), domain))
