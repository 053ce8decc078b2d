"""Constraints built from the domain's predicates and the scene's objects.

A GBNF grammar (llama.cpp) or a JSON schema (OpenAI structured outputs, vLLM guided decoding)
that admits only atoms of known predicates over names of the right type, so syntax errors and
invented objects cannot be written.  Every repetition is bounded: with an unbounded `atom+` a
small model loops until max_tokens and returns a cut-off answer.

In JSON an atom is an object whose keys are the predicate's parameter names:
`{"predicate": "on", "o1": "b2", "o2": "b1"}`; an action the same with "action" as its key.
Named keys, not an argument list, because OpenAI's strict schemas cannot type list positions.
"""

from __future__ import annotations

import json
import re
from collections.abc import Mapping, Sequence
from typing import Any

from llmmap.llm.errors import LlmAnswerError
from llmmap.pddl.model import ROOT_TYPE, Atom, Domain, Problem, TypedName

GOAL_KEY = "predicate"
ACTION_KEY = "action"


def typed_names(domain: Domain, objects: Mapping[str, str], typ: str) -> tuple[str, ...]:
    """Return the names that may stand where a parameter of type `typ` stands.

    The bimanual domain's `object` is PDDL's root type, so a checker takes any name there;
    the constraint takes only names declared `- object`, the movable things the domain means."""
    if typ == ROOT_TYPE:
        return tuple(sorted(n for n, t in objects.items() if t == ROOT_TYPE))
    return tuple(sorted(n for n, t in objects.items() if domain.is_subtype(t, typ)))


def param_key(param: TypedName) -> str:
    return param.name.lstrip("?")


# --- GBNF -------------------------------------------------------------------------------


def _literal(text: str) -> str:
    return json.dumps(text)  # a JSON string of ASCII text is a valid GBNF literal


_INDENT = "\n    "  # init and goal atoms, and declarations, one to a line


def _rule(name: str) -> str:
    return "t-" + re.sub(r"[^a-zA-Z0-9]", "-", name)


def _atom_rules(domain: Domain, objects: Mapping[str, str]) -> list[str]:
    """Return `atom ::= ...` with one alternative per predicate, and a rule per type used."""
    alternatives = []
    used: set[str] = set()
    for pred in domain.predicates.values():
        types = [p.type for p in pred.params]
        if not all(typed_names(domain, objects, t) for t in types):
            continue  # no name fits a parameter: no atom of this predicate can be written
        parts = [_literal("(" + pred.name)] + [f'" " {_rule(t)}' for t in types] + ['")"']
        alternatives.append(" ".join(parts))
        used |= set(types)
    rules = ["atom ::= " + " | ".join(alternatives)]  # GBNF ends a rule at a bare newline
    for t in sorted(used):
        names = " | ".join(_literal(n) for n in typed_names(domain, objects, t))
        rules.append(f"{_rule(t)} ::= {names}")
    return rules


def goal_text(goal: Sequence[Atom]) -> str:
    """Return a goal laid out as goal_grammar writes it, for the prompt's examples."""
    return "(and" + "".join(f"\n  {a}" for a in goal) + ")"


def problem_text(problem: Problem, domain: Domain) -> str:
    """Return a problem laid out as problem_grammar writes it, for the prompt's examples."""
    decls = "".join(f"\n    {n} - {t}" for n, t in problem.objects.items())
    init = "".join(f"\n    {a}" for a in sorted(problem.init))
    goal = "".join(f"\n    {a}" for a in problem.goal)
    return (
        f"(define (problem {problem.name})\n  (:domain {domain.name})\n  (:objects{decls}\n  )"
        f"\n  (:init{init}\n  )\n  (:goal (and{goal}))\n)"
    )


def goal_grammar(domain: Domain, objects: Mapping[str, str], max_atoms: int) -> str:
    """Return a GBNF grammar for `(and ATOM ...)` with 1 to max_atoms atoms."""
    root = f'root ::= "(and" line{{1,{max_atoms}}} ")"'
    return "\n".join([root, 'line ::= "\\n  " atom', *_atom_rules(domain, objects)]) + "\n"


def problem_grammar(
    domain: Domain,
    objects: Mapping[str, str],
    problem_name: str,
    max_init: int,
    max_goal: int,
) -> str:
    """Return a GBNF grammar for a whole problem over the given objects (constants left out).

    Each object may be declared once, in the order given: a model can leave one out (and be
    told so by the checker) but cannot declare one twice or loop over the declarations."""
    declared = [(n, t) for n, t in objects.items() if n not in domain.constants]
    head = f"(define (problem {problem_name})\n  (:domain {domain.name})\n  (:objects"
    decls = " ".join(f"({_literal(_INDENT + f'{n} - {t}')})?" for n, t in declared)
    root = " ".join(
        [
            "root ::=",
            _literal(head),
            "decls",
            _literal("\n  )\n  (:init"),
            f"line{{1,{max_init}}}",
            _literal("\n  )\n  (:goal (and"),
            f"line{{1,{max_goal}}}",
            _literal("))\n)"),
        ]
    )
    rules = [root, f"decls ::= {decls}", f"line ::= {_literal(_INDENT)} atom"]
    return "\n".join(rules + _atom_rules(domain, objects)) + "\n"


# --- JSON schema ------------------------------------------------------------------------


def _variant(
    key: str,
    name: str,
    params: Sequence[TypedName],
    domain: Domain,
    objects: Mapping[str, str],
) -> dict | None:
    props: dict[str, Any] = {key: {"type": "string", "enum": [name]}}
    for p in params:
        names = typed_names(domain, objects, p.type)
        if not names:
            return None
        if param_key(p) in props:
            raise ValueError(f"{name}: parameter {p.name} clashes with the key {key!r}")
        props[param_key(p)] = {"type": "string", "enum": list(names)}
    return {
        "type": "object",
        "properties": props,
        "required": list(props),
        "additionalProperties": False,
    }


def _array(items: dict, max_items: int) -> dict:
    return {"type": "array", "items": items, "minItems": 1, "maxItems": max_items}


def _object(props: dict[str, Any]) -> dict:
    return {
        "type": "object",
        "properties": props,
        "required": list(props),
        "additionalProperties": False,
    }


def atom_schema(domain: Domain, objects: Mapping[str, str]) -> dict:
    variants = [
        _variant(GOAL_KEY, p.name, p.params, domain, objects) for p in domain.predicates.values()
    ]
    return {"anyOf": [v for v in variants if v is not None]}


def goal_schema(domain: Domain, objects: Mapping[str, str], max_atoms: int) -> dict:
    """Return a schema for {"goal": [atom, ...]} with 1 to max_atoms atoms."""
    return _object({"goal": _array(atom_schema(domain, objects), max_atoms)})


def problem_schema(
    domain: Domain, objects: Mapping[str, str], max_init: int, max_goal: int
) -> dict:
    """Return a schema for {"objects": [...], "init": [atom, ...], "goal": [atom, ...]}."""
    declared = sorted((n, t) for n, t in objects.items() if n not in domain.constants)
    decl = {"anyOf": [_object({"name": {"enum": [n]}, "type": {"enum": [t]}}) for n, t in declared]}
    atom = atom_schema(domain, objects)
    return _object(
        {
            "objects": _array(decl, len(declared)),
            "init": _array(atom, max_init),
            "goal": _array(atom, max_goal),
        }
    )


def plan_schema(domain: Domain, objects: Mapping[str, str], max_steps: int, hands: int = 2) -> dict:
    """Return a schema for {"steps": [[action, ...], ...]}: at most one action per hand a step."""
    variants = [
        _variant(ACTION_KEY, a.name, a.params, domain, objects) for a in domain.actions.values()
    ]
    action = {"anyOf": [v for v in variants if v is not None]}
    return _object({"steps": _array(_array(action, hands), max_steps)})


def schema_text(schema: dict) -> str:
    return json.dumps(schema, sort_keys=True)


# --- reading JSON answers back ----------------------------------------------------------


def json_items(value: object, field: str) -> list[object]:
    """Return value[field] as a list, or raise LlmAnswerError saying what is missing."""
    if not isinstance(value, dict) or field not in value:
        raise LlmAnswerError(f'the JSON answer has no "{field}" field')
    items = value[field]
    if not isinstance(items, list):
        raise LlmAnswerError(f'"{field}" must be a list, got {type(items).__name__}')
    return items


def named_args(
    item: object, key: str, schemas: Mapping[str, Sequence[TypedName]], where: str
) -> tuple[str, tuple[str, ...]]:
    """Return (name, positional args) of a JSON atom or action written with named keys.

    A plain `"args": [...]` list is accepted too, for models that ignore the format."""
    if not isinstance(item, dict):
        raise LlmAnswerError(f"{where}: expected an object, got {json.dumps(item)[:60]}")
    name = item.get(key)
    if name not in schemas:
        known = ", ".join(schemas)
        raise LlmAnswerError(f"{where}: unknown {key} {name!r} (known: {known})")
    params = schemas[name]
    if isinstance(item.get("args"), list):
        return name, tuple(str(a) for a in item["args"])
    missing = [param_key(p) for p in params if param_key(p) not in item]
    if missing:
        raise LlmAnswerError(f"{where}: {name} lacks {', '.join(map(repr, missing))}")
    return name, tuple(str(item[param_key(p)]) for p in params)


def atoms_from_json(items: Sequence[object], domain: Domain, where: str) -> tuple[Atom, ...]:
    schemas = {name: pred.params for name, pred in domain.predicates.items()}
    return tuple(
        Atom(*named_args(item, GOAL_KEY, schemas, f"{where}[{i}]")) for i, item in enumerate(items)
    )
