import json
import re

import pytest

from llmmap.llm import grammar
from llmmap.llm.errors import LlmAnswerError
from llmmap.pddl.model import Atom
from llmmap.pddl.parser import parse_goal, parse_problem
from llmmap.problem.initial_state import initial_atoms, scene_objects
from llmmap.problem.prompts import examples

SCENE = examples()[0].scene


@pytest.fixture
def objects(domain):
    return {**domain.constants, **scene_objects(SCENE)}


def _outside_literals(gbnf: str) -> str:
    return re.sub(r'"(?:[^"\\]|\\.)*"', '""', re.sub(r"\[[^\]]*\]", "[]", gbnf))


def _literals(gbnf: str) -> set[str]:
    return {json.loads(m) for m in re.findall(r'"(?:[^"\\]|\\.)*"', gbnf)}


def test_every_repetition_in_the_grammars_is_bounded(domain, objects):
    for gbnf in (
        grammar.goal_grammar(domain, objects, 8),
        grammar.problem_grammar(domain, objects, "p", 40, 8),
    ):
        rules = _outside_literals(gbnf)
        assert "+" not in rules and "*" not in rules
        assert re.findall(r"\{(\d+),(\d*)\}", rules)
        assert all(upper for _, upper in re.findall(r"\{(\d+),(\d*)\}", rules))


def test_the_goal_grammar_names_only_domain_predicates_and_scene_objects(domain, objects):
    words = set()
    for literal in _literals(grammar.goal_grammar(domain, objects, 8)):
        words |= set(literal.replace("(", " ").replace(")", " ").split())
    assert words == {"and"} | set(domain.predicates) | set(objects)


def test_arguments_are_typed(domain, objects):
    gbnf = grammar.goal_grammar(domain, objects, 8)
    assert 't-hand ::= "left" | "right"\n' in gbnf
    assert 't-object ::= "orange_block" | "white_block"\n' in gbnf
    assert '"(on" " " t-object " " t-object ")"' in gbnf


def test_the_problem_grammar_declares_scene_objects_only(domain, objects):
    gbnf = grammar.problem_grammar(domain, objects, "stack_seed0", 40, 8)
    assert "(define (problem stack_seed0)" in gbnf
    decls = next(line for line in gbnf.splitlines() if line.startswith("decls ::="))
    assert '("\\n    tray - point")?' in decls and '("\\n    white_block - object")?' in decls
    assert decls.count("white_block - object") == 1  # declared once at most, never looped
    assert '("\\n    left - hand")?' in decls  # the hands are objects of the problem


def test_the_example_layouts_parse_as_the_grammar_writes_them(domain):
    goal = (Atom("on", ("a", "b")), Atom("is_free", ("a",)))
    assert grammar.goal_text(goal) == "(and\n  (on a b)\n  (is_free a))"
    assert parse_goal(grammar.goal_text(goal)) == goal
    problem = parse_problem(
        "(define (problem p) (:domain bimanual) (:objects a b - object) (:init (is_free a))"
        " (:goal (on a b)))"
    )
    assert parse_problem(grammar.problem_text(problem, domain)) == problem


def test_the_schemas_enumerate_scene_names_and_bound_every_list(domain, objects):
    schema = grammar.problem_schema(domain, objects, 40, 8)
    text = grammar.schema_text(schema)
    enums = {v for m in re.findall(r'"enum": \[([^\]]*)\]', text) for v in json.loads(f"[{m}]")}
    names = set(objects) | set(domain.predicates) | set(domain.types)
    assert enums <= names
    assert '"maxItems": 40' in text and '"maxItems": 8' in text
    plan = grammar.plan_schema(domain, objects, 12)
    assert plan["properties"]["steps"]["maxItems"] == 12
    assert plan["properties"]["steps"]["items"]["maxItems"] == 2  # one action per hand


def test_json_atoms_read_back_by_parameter_name_or_argument_list(domain):
    items = [
        {"predicate": "on", "o1": "a", "o2": "b"},
        {"predicate": "is_free", "args": ["a"]},
    ]
    assert grammar.atoms_from_json(items, domain, "goal") == (
        Atom("on", ("a", "b")),
        Atom("is_free", ("a",)),
    )
    with pytest.raises(LlmAnswerError, match=r"goal\[0\]: unknown predicate 'stacked'"):
        grammar.atoms_from_json([{"predicate": "stacked"}], domain, "goal")
    with pytest.raises(LlmAnswerError, match=r"goal\[0\]: on lacks 'o2'"):
        grammar.atoms_from_json([{"predicate": "on", "o1": "a"}], domain, "goal")


def test_init_bound_leaves_room_beyond_perception(domain, objects):
    n = len(initial_atoms(SCENE))
    gbnf = grammar.problem_grammar(domain, objects, "p", n + 20, 8)
    assert f"line{{1,{n + 20}}}" in gbnf
