"""Read PDDL domain and problem text into the typed model, with errors that name the line."""

from __future__ import annotations

import re
from dataclasses import dataclass

from llmmap.errors import PddlError
from llmmap.pddl.model import ROOT_TYPE, ActionSchema, Atom, Domain, Predicate, Problem, TypedName

_TOKEN = re.compile(r";[^\n]*|\(|\)|[^\s()]+|\s+")


@dataclass(frozen=True)
class Sym:
    """A symbol with the line it was read from."""

    text: str
    line: int


@dataclass(frozen=True)
class Expr:
    """A parenthesised list with the line of its opening parenthesis."""

    items: tuple[Sym | Expr, ...]
    line: int

    def head(self) -> str:
        return self.items[0].text.lower() if self.items and isinstance(self.items[0], Sym) else ""


def read_sexpr(text: str, what: str = "PDDL") -> Expr:
    """Parse one top-level parenthesised expression; reject anything around it."""
    stack: list[tuple[list, int]] = []
    top: Expr | None = None
    line = 1
    for match in _TOKEN.finditer(text):
        tok = match.group()
        if tok.startswith(";") or tok.isspace():
            line += tok.count("\n")
            continue
        if top is not None:
            raise PddlError(f"{what} line {line}: text after the end of the definition: {tok!r}")
        if tok == "(":
            stack.append(([], line))
        elif tok == ")":
            if not stack:
                raise PddlError(f"{what} line {line}: unbalanced ')'")
            items, start = stack.pop()
            expr = Expr(tuple(items), start)
            if stack:
                stack[-1][0].append(expr)
            else:
                top = expr
        elif not stack:
            raise PddlError(f"{what} line {line}: expected '(' but found {tok!r}")
        else:
            stack[-1][0].append(Sym(tok.lower(), line))
    if stack:
        raise PddlError(f"{what} line {stack[-1][1]}: '(' is never closed")
    if top is None:
        raise PddlError(f"{what}: no definition found (empty text)")
    return top


def _symbols(expr: Expr, what: str) -> list[Sym]:
    syms = []
    for item in expr.items:
        if not isinstance(item, Sym):
            raise PddlError(f"{what} line {item.line}: expected a name, found a list")
        syms.append(item)
    return syms


def _typed_list(syms: list[Sym], what: str, default_type: str = ROOT_TYPE) -> list[TypedName]:
    """Read `a b - t c - u d` into typed names; untyped names get the default type."""
    out: list[TypedName] = []
    pending: list[str] = []
    i = 0
    while i < len(syms):
        if syms[i].text == "-":
            if i + 1 >= len(syms):
                raise PddlError(f"{what} line {syms[i].line}: '-' without a type after it")
            if not pending:
                raise PddlError(f"{what} line {syms[i].line}: type without names before it")
            out.extend(TypedName(n, syms[i + 1].text) for n in pending)
            pending = []
            i += 2
            continue
        pending.append(syms[i].text)
        i += 1
    out.extend(TypedName(n, default_type) for n in pending)
    return out


def _atom(expr: Expr | Sym, what: str) -> Atom:
    if isinstance(expr, Sym):
        raise PddlError(
            f"{what} line {expr.line}: expected an atom like (pred a b), found {expr.text!r}"
        )
    syms = _symbols(expr, what)
    if not syms:
        raise PddlError(f"{what} line {expr.line}: empty atom ()")
    return Atom(syms[0].text, tuple(s.text for s in syms[1:]))


def _conjunction(expr: Expr | Sym, what: str, allow_not: bool) -> tuple[list[Atom], list[Atom]]:
    """Split a formula into positive and negated atoms; only `and` and (if allowed) `not`."""
    if isinstance(expr, Expr) and expr.head() == "and":
        pos: list[Atom] = []
        neg: list[Atom] = []
        for part in expr.items[1:]:
            p, n = _conjunction(part, what, allow_not)
            pos += p
            neg += n
        return pos, neg
    if isinstance(expr, Expr) and expr.head() == "not":
        if not allow_not:
            raise PddlError(f"{what} line {expr.line}: negation is not supported here")
        if len(expr.items) != 2:
            raise PddlError(f"{what} line {expr.line}: (not ...) takes exactly one atom")
        return [], [_atom(expr.items[1], what)]
    if isinstance(expr, Expr) and expr.head() in {"or", "imply", "forall", "exists", "when"}:
        raise PddlError(
            f"{what} line {expr.line}: '{expr.head()}' is not supported; "
            "write a conjunction of atoms: (and (pred a b) ...)"
        )
    return [_atom(expr, what)], []


def _sections(expr: Expr, what: str) -> dict[str, Expr]:
    out = {}
    for item in expr.items[2:]:
        if not isinstance(item, Expr) or not item.head().startswith(":"):
            line = item.line
            raise PddlError(f"{what} line {line}: expected a section like (:init ...)")
        out.setdefault(item.head(), item)
    return out


def _check_define(expr: Expr, kind: str, what: str) -> str:
    if expr.head() != "define" or len(expr.items) < 2 or not isinstance(expr.items[1], Expr):
        raise PddlError(f"{what} line {expr.line}: expected (define ({kind} NAME) ...)")
    header = _symbols(expr.items[1], what)
    if len(header) != 2 or header[0].text != kind:
        raise PddlError(f"{what} line {expr.line}: expected ({kind} NAME) after define")
    return header[1].text


def parse_domain(text: str) -> Domain:
    """Parse a STRIPS+typing domain."""
    what = "domain"
    expr = read_sexpr(text, what)
    name = _check_define(expr, "domain", what)
    types: dict[str, str] = {ROOT_TYPE: ROOT_TYPE}
    top_level: set[str] = set()
    constants: dict[str, str] = {}
    predicates: dict[str, Predicate] = {}
    actions: dict[str, ActionSchema] = {}
    requirements: tuple[str, ...] = ()
    for item in expr.items[2:]:
        if not isinstance(item, Expr):
            raise PddlError(f"{what} line {item.line}: unexpected {item.text!r}")
        head = item.head()
        if head == ":requirements":
            requirements = tuple(s.text for s in _symbols(item, what)[1:])
        elif head == ":types":
            for t in _typed_list(_symbols(item, what)[1:], what, default_type=""):
                if t.name != ROOT_TYPE:
                    types[t.name] = t.type or ROOT_TYPE
                if not t.type:
                    top_level.add(t.name)
        elif head == ":constants":
            constants.update((t.name, t.type) for t in _typed_list(_symbols(item, what)[1:], what))
        elif head == ":predicates":
            for p in item.items[1:]:
                if not isinstance(p, Expr):
                    raise PddlError(f"{what} line {p.line}: expected (predicate ?x - type)")
                syms = _symbols(p, what)
                predicates[syms[0].text] = Predicate(
                    syms[0].text, tuple(_typed_list(syms[1:], what))
                )
        elif head == ":action":
            action = _parse_action(item, what)
            actions[action.name] = action
        else:
            raise PddlError(f"{what} line {item.line}: section {head} is not supported")
    return Domain(name, types, constants, predicates, actions, requirements, frozenset(top_level))


def _parse_action(expr: Expr, what: str) -> ActionSchema:
    if len(expr.items) < 2 or not isinstance(expr.items[1], Sym):
        raise PddlError(f"{what} line {expr.line}: action without a name")
    name = expr.items[1].text
    fields: dict[str, Expr | Sym] = {}
    items = expr.items[2:]
    for key, value in zip(items[::2], items[1::2], strict=False):
        if not isinstance(key, Sym) or not key.text.startswith(":"):
            raise PddlError(f"{what} line {expr.line}: action {name}: expected :parameters etc.")
        fields[key.text] = value
    params_expr = fields.get(":parameters", Expr((), expr.line))
    if not isinstance(params_expr, Expr):
        raise PddlError(f"{what} line {expr.line}: action {name}: :parameters must be a list")
    params = tuple(_typed_list(_symbols(params_expr, what), what))
    pre: list[Atom] = []
    if ":precondition" in fields:
        pre, _ = _conjunction(fields[":precondition"], what, allow_not=False)
    add: list[Atom] = []
    delete: list[Atom] = []
    if ":effect" in fields:
        add, delete = _conjunction(fields[":effect"], what, allow_not=True)
    return ActionSchema(name, params, tuple(pre), tuple(add), tuple(delete))


def parse_problem(text: str) -> Problem:
    """Parse a problem whose goal is a conjunction of positive atoms."""
    what = "problem"
    expr = read_sexpr(text, what)
    name = _check_define(expr, "problem", what)
    sections = _sections(expr, what)
    if ":domain" not in sections:
        raise PddlError(f"{what}: missing (:domain NAME)")
    domain_syms = _symbols(sections[":domain"], what)
    if len(domain_syms) != 2:
        raise PddlError(f"{what} line {sections[':domain'].line}: expected (:domain NAME)")
    objects: dict[str, str] = {}
    if ":objects" in sections:
        for t in _typed_list(_symbols(sections[":objects"], what)[1:], what):
            if t.name in objects:
                raise PddlError(f"{what}: object {t.name!r} is declared twice")
            objects[t.name] = t.type
    if ":init" not in sections:
        raise PddlError(f"{what}: missing (:init ...)")
    init = [_atom(a, what) for a in sections[":init"].items[1:]]
    if ":goal" not in sections:
        raise PddlError(f"{what}: missing (:goal ...)")
    goal_expr = sections[":goal"]
    if len(goal_expr.items) != 2:
        raise PddlError(f"{what} line {goal_expr.line}: (:goal ...) takes exactly one formula")
    goal, _ = _conjunction(goal_expr.items[1], what, allow_not=False)
    return Problem(name, domain_syms[1].text, objects, frozenset(init), tuple(goal))


def parse_goal(text: str) -> tuple[Atom, ...]:
    """Parse a goal formula alone, such as `(and (on a b) (on b c))`."""
    goal, _ = _conjunction(read_sexpr(text, "goal"), "goal", allow_not=False)
    return tuple(goal)
