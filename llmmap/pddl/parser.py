"""Read PDDL domain and problem text into the typed model, with errors that name the line.

Tokens are split as Fast Downward splits them: `(`, `)` and whitespace end a name, and `?`
starts a variable even without a space before it, so `(aircraft?a)` is `aircraft` applied to
`?a`.  Every name an action or a problem uses must be declared: a misspelt predicate would
otherwise be an atom that silently never holds.
"""

from __future__ import annotations

import re
from dataclasses import dataclass

from llmmap.errors import PddlError
from llmmap.pddl.model import (
    COST_FUNCTION,
    ROOT_TYPE,
    ActionSchema,
    Atom,
    Domain,
    Predicate,
    Problem,
    TypedName,
    either_members,
    either_type,
)

_TOKEN = re.compile(r";[^\n]*|\(|\)|\?[^\s()?]*|[^\s()?]+|\s+")

# Requirements whose constructs this reader refuses, so the message can name them.
_REFUSED = {
    "not": ":negative-preconditions",
    "=": ":equality",
    "or": ":disjunctive-preconditions",
    "imply": ":disjunctive-preconditions",
    "exists": ":existential-preconditions",
    "forall": ":universal-preconditions",
    "when": ":conditional-effects",
}
_NUMERIC_EFFECTS = {"increase", "decrease", "assign", "scale-up", "scale-down"}
_NUMBER_TYPE = "number"


@dataclass(frozen=True)
class Sym:
    """A symbol with the line (and column) it was read from."""

    text: str
    line: int
    column: int = 0


@dataclass(frozen=True)
class Expr:
    """A parenthesised list with the line (and column) of its opening parenthesis."""

    items: tuple[Sym | Expr, ...]
    line: int
    column: int = 0

    def head(self) -> str:
        return self.items[0].text.lower() if self.items and isinstance(self.items[0], Sym) else ""


def _at(what: str, node: Sym | Expr) -> str:
    """Where a node is, for an error message: `domain line 12, column 5`."""
    return f"{what} line {node.line}, column {node.column}"


def read_sexpr(text: str, what: str = "PDDL") -> Expr:
    """Parse one top-level parenthesised expression; reject anything around it."""
    stack: list[tuple[list, int, int]] = []
    top: Expr | None = None
    line = 1
    line_start = 0  # offset of the current line's first character
    for match in _TOKEN.finditer(text):
        tok = match.group()
        if tok.startswith(";") or tok.isspace():
            if "\n" in tok:
                line += tok.count("\n")
                line_start = match.start() + tok.rindex("\n") + 1
            continue
        column = match.start() - line_start + 1
        if top is not None:
            raise PddlError(f"{what} line {line}: text after the end of the definition: {tok!r}")
        if tok == "(":
            stack.append(([], line, column))
        elif tok == ")":
            if not stack:
                raise PddlError(f"{what} line {line}: unbalanced ')'")
            items, start, start_column = stack.pop()
            expr = Expr(tuple(items), start, start_column)
            if stack:
                stack[-1][0].append(expr)
            else:
                top = expr
        elif not stack:
            raise PddlError(f"{what} line {line}: expected '(' but found {tok!r}")
        else:
            stack[-1][0].append(Sym(tok.lower(), line, column))
    if stack:
        raise PddlError(f"{what} line {stack[-1][1]}: '(' is never closed")
    if top is None:
        raise PddlError(f"{what}: no definition found (empty text)")
    return top


def _symbols(expr: Expr, what: str) -> list[Sym]:
    syms = []
    for item in expr.items:
        if not isinstance(item, Sym):
            raise PddlError(f"{_at(what, item)}: expected a name, found a list")
        syms.append(item)
    return syms


def _type_name(item: Sym | Expr, what: str) -> str:
    """A type after `-`: a name, or `(either t1 t2 ...)`."""
    if isinstance(item, Sym):
        return item.text
    syms = _symbols(item, what)
    if item.head() != "either" or len(syms) < 2:
        raise PddlError(f"{_at(what, item)}: expected a type name or (either TYPE ...)")
    return either_type(s.text for s in syms[1:])


def _typed_list(
    items: tuple[Sym | Expr, ...] | list[Sym], what: str, default_type: str = ROOT_TYPE
) -> list[tuple[TypedName, Sym]]:
    """Read `a b - t c - (either u v) d` into typed names, each with the symbol it came from;
    untyped names get the default type."""
    out: list[tuple[TypedName, Sym]] = []
    pending: list[Sym] = []
    i = 0
    while i < len(items):
        item = items[i]
        if not isinstance(item, Sym):
            raise PddlError(f"{_at(what, item)}: expected a name, found a list")
        if item.text == "-":
            if i + 1 >= len(items):
                raise PddlError(f"{what} line {item.line}: '-' without a type after it")
            if not pending:
                raise PddlError(f"{what} line {item.line}: type without names before it")
            typ = _type_name(items[i + 1], what)
            out.extend((TypedName(s.text, typ), s) for s in pending)
            pending = []
            i += 2
            continue
        pending.append(item)
        i += 1
    out.extend((TypedName(s.text, default_type), s) for s in pending)
    return out


@dataclass(frozen=True)
class _Scope:
    """What a formula may name: the domain's predicates and constants (or the problem's
    objects) and, inside an action, its parameters."""

    predicates: dict[str, Predicate]
    names: frozenset[str]
    variables: frozenset[str] = frozenset()
    known: str = "a constant of the domain"
    functions: dict[str, Predicate] | None = None
    # In a problem: each object's type, and the domain to check it against the predicate's.
    typed: tuple[Domain, dict[str, str]] | None = None

    def atom(self, expr: Expr, syms: list[Sym], what: str) -> Atom:
        name = syms[0]
        pred = self.predicates.get(name.text)
        if pred is None:
            raise PddlError(f"{_at(what, expr)}: undeclared predicate {name.text!r}")
        if len(syms) - 1 != pred.arity:
            raise PddlError(
                f"{_at(what, expr)}: {name.text} takes {pred.arity} arguments, got {len(syms) - 1}"
            )
        for arg in syms[1:]:
            if arg.text.startswith("?"):
                if arg.text not in self.variables:
                    raise PddlError(f"{_at(what, arg)}: undeclared variable {arg.text!r}")
            elif arg.text not in self.names:
                raise PddlError(f"{_at(what, arg)}: {arg.text!r} is not {self.known}")
        if self.typed is not None:
            domain, types = self.typed
            for arg, param in zip(syms[1:], pred.params, strict=True):
                if not domain.is_subtype(types[arg.text], param.type):
                    raise PddlError(
                        f"{_at(what, arg)}: {arg.text!r} has type {types[arg.text]}, "
                        f"{name.text} needs type {param.type}"
                    )
        return Atom(name.text, tuple(s.text for s in syms[1:]))


def _atom(expr: Expr | Sym, what: str, scope: _Scope | None = None) -> Atom:
    if isinstance(expr, Sym):
        raise PddlError(
            f"{what} line {expr.line}: expected an atom like (pred a b), found {expr.text!r}"
        )
    syms = _symbols(expr, what)
    if not syms:
        raise PddlError(f"{what} line {expr.line}: empty atom ()")
    if syms[0].text in _REFUSED:
        raise _refusal(expr, syms[0].text, what)
    if scope is not None:
        return scope.atom(expr, syms, what)
    return Atom(syms[0].text, tuple(s.text for s in syms[1:]))


def _refusal(expr: Expr, head: str, what: str) -> PddlError:
    return PddlError(
        f"{_at(what, expr)}: '{head}' is not supported (it needs {_REFUSED[head]}); "
        "write a conjunction of atoms: (and (pred a b) ...)"
    )


@dataclass
class _Effect:
    add: list[Atom]
    delete: list[Atom]
    cost: list[int | Atom]


def _conjunction(expr: Expr | Sym, what: str, scope: _Scope | None = None) -> list[Atom]:
    """Read a precondition or goal: a conjunction of positive atoms."""
    if isinstance(expr, Expr) and not expr.items:  # `()`: no condition
        return []
    if isinstance(expr, Expr) and expr.head() == "and":
        return [a for part in expr.items[1:] for a in _conjunction(part, what, scope)]
    if isinstance(expr, Expr) and expr.head() in _REFUSED:
        raise _refusal(expr, expr.head(), what)
    return [_atom(expr, what, scope)]


def _effect(expr: Expr | Sym, what: str, scope: _Scope | None, out: _Effect) -> None:
    """Read an effect: atoms, negated atoms and `(increase (total-cost) N)`."""
    if isinstance(expr, Expr) and expr.head() == "and":
        for part in expr.items[1:]:
            _effect(part, what, scope, out)
    elif isinstance(expr, Expr) and expr.head() == "not":
        if len(expr.items) != 2:
            raise PddlError(f"{what} line {expr.line}: (not ...) takes exactly one atom")
        out.delete.append(_atom(expr.items[1], what, scope))
    elif isinstance(expr, Expr) and expr.head() in _NUMERIC_EFFECTS:
        out.cost.append(_cost_term(expr, what, scope))
    elif isinstance(expr, Expr) and expr.head() in {"forall", "when"}:
        raise _refusal(expr, expr.head(), what)
    else:
        out.add.append(_atom(expr, what, scope))


def _cost_term(expr: Expr, what: str, scope: _Scope | None) -> int | Atom:
    """Read `(increase (total-cost) N)` or `(increase (total-cost) (f ?x ...))`."""
    target = expr.items[1] if len(expr.items) == 3 else None
    if (
        expr.head() != "increase"
        or not isinstance(target, Expr)
        or [s.text for s in _symbols(target, what)] != [COST_FUNCTION]
    ):
        raise PddlError(
            f"{_at(what, expr)}: numeric effects are not supported, only "
            f"(increase ({COST_FUNCTION}) N) of :action-costs"
        )
    amount = expr.items[2]
    if isinstance(amount, Sym):
        return _cost_number(amount, what)
    syms = _symbols(amount, what)
    if not syms:
        raise PddlError(f"{_at(what, amount)}: empty cost term ()")
    if scope is not None and scope.functions is not None:
        function = scope.functions.get(syms[0].text)
        if function is None or function.arity != len(syms) - 1:
            raise PddlError(f"{_at(what, amount)}: undeclared function {syms[0].text!r}")
        for arg in syms[1:]:
            if arg.text.startswith("?") and arg.text not in scope.variables:
                raise PddlError(f"{_at(what, arg)}: undeclared variable {arg.text!r}")
    return Atom(syms[0].text, tuple(s.text for s in syms[1:]))


def _cost_number(sym: Sym, what: str) -> int:
    try:
        value = float(sym.text)
    except ValueError:
        raise PddlError(f"{_at(what, sym)}: expected a number, found {sym.text!r}") from None
    if value < 0 or value != int(value):
        raise PddlError(f"{_at(what, sym)}: action costs must be whole numbers >= 0")
    return int(value)


def _check_define(expr: Expr, kind: str, what: str) -> str:
    if expr.head() != "define" or len(expr.items) < 2 or not isinstance(expr.items[1], Expr):
        raise PddlError(f"{what} line {expr.line}: expected (define ({kind} NAME) ...)")
    header = _symbols(expr.items[1], what)
    if len(header) != 2 or header[0].text != kind:
        raise PddlError(f"{what} line {expr.line}: expected ({kind} NAME) after define")
    return header[1].text


def _check_type(types: dict[str, str], typ: str, sym: Sym | Expr, what: str) -> None:
    for member in either_members(typ):
        if member not in types:
            raise PddlError(f"{_at(what, sym)}: undeclared type {member!r}")


def parse_domain(text: str) -> Domain:
    """Parse a STRIPS domain with typing, `either` types, constants and action costs."""
    what = "domain"
    expr = read_sexpr(text, what)
    name = _check_define(expr, "domain", what)
    types: dict[str, str] = {ROOT_TYPE: ROOT_TYPE}
    top_level: set[str] = set()
    constants: dict[str, str] = {}
    predicates: dict[str, Predicate] = {}
    functions: dict[str, Predicate] = {}
    requirements: tuple[str, ...] = ()
    action_exprs: list[Expr] = []
    typed: list[tuple[str, Sym | Expr]] = []  # every type used, checked once all are declared
    for item in expr.items[2:]:
        if not isinstance(item, Expr):
            raise PddlError(f"{what} line {item.line}: unexpected {item.text!r}")
        head = item.head()
        if head == ":requirements":
            requirements = tuple(s.text for s in _symbols(item, what)[1:])
        elif head == ":types":
            for t, sym in _typed_list(item.items[1:], what, default_type=""):
                if t.name != ROOT_TYPE:
                    types[t.name] = t.type or ROOT_TYPE
                if not t.type:
                    top_level.add(t.name)
                else:
                    typed.append((t.type, sym))
        elif head == ":constants":
            for t, sym in _typed_list(item.items[1:], what):
                constants[t.name] = t.type
                typed.append((t.type, sym))
        elif head == ":predicates":
            for p in item.items[1:]:
                pred = _predicate(p, what, typed)
                predicates[pred.name] = pred
        elif head == ":functions":
            functions.update(_functions(item, what, typed))
        elif head == ":action":
            action_exprs.append(item)
        else:
            raise PddlError(f"{what} line {item.line}: section {head} is not supported")
    for typ, sym in typed:
        _check_type(types, typ, sym, what)
    actions: dict[str, ActionSchema] = {}
    for item in action_exprs:
        action = _parse_action(item, what, predicates, constants, types, functions)
        actions[action.name] = action
    return Domain(
        name,
        types,
        constants,
        predicates,
        actions,
        requirements,
        frozenset(top_level),
        functions=functions,
    )


def _predicate(p: Sym | Expr, what: str, typed: list) -> Predicate:
    if not isinstance(p, Expr) or not p.items or not isinstance(p.items[0], Sym):
        raise PddlError(f"{what} line {p.line}: expected (predicate ?x - type)")
    params = _typed_list(p.items[1:], what)
    typed += [(t.type, sym) for t, sym in params]
    return Predicate(p.items[0].text, _distinct(t for t, _ in params))


def _distinct(params) -> tuple[TypedName, ...]:
    """Rename repeated parameter names, as in IPC logistics' (in ?obj ?obj): a predicate's
    parameter names mean nothing, but writers for other planners must not repeat them."""
    out: list[TypedName] = []
    for t in params:
        name, n = t.name, 1
        while any(o.name == name for o in out):
            n += 1
            name = f"{t.name}{n}"
        out.append(TypedName(name, t.type))
    return tuple(out)


def _functions(item: Expr, what: str, typed: list) -> dict[str, Predicate]:
    """Read `(:functions (total-cost) - number (f ?x - t) - number)`: numeric functions."""
    out: dict[str, Predicate] = {}
    items = item.items[1:]
    i = 0
    while i < len(items):
        f = items[i]
        if not isinstance(f, Expr) or not f.items or not isinstance(f.items[0], Sym):
            raise PddlError(f"{_at(what, f)}: expected (function ?x - type) in :functions")
        i += 1
        if i < len(items) and isinstance(items[i], Sym) and items[i].text == "-":
            kind = items[i + 1] if i + 1 < len(items) else None
            if not isinstance(kind, Sym) or kind.text != _NUMBER_TYPE:
                raise PddlError(f"{_at(what, f)}: only functions of type number are supported")
            i += 2
        params = _typed_list(f.items[1:], what)
        typed += [(t.type, sym) for t, sym in params]
        out[f.items[0].text] = Predicate(f.items[0].text, tuple(t for t, _ in params))
    return out


def _parse_action(
    expr: Expr,
    what: str,
    predicates: dict[str, Predicate],
    constants: dict[str, str],
    types: dict[str, str],
    functions: dict[str, Predicate],
) -> ActionSchema:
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
    typed = _typed_list(params_expr.items, what)
    for t, sym in typed:
        if not t.name.startswith("?"):
            raise PddlError(f"{_at(what, sym)}: action {name}: parameter {t.name!r} needs a '?'")
        _check_type(types, t.type, sym, what)
    params = tuple(t for t, _ in typed)
    variables = frozenset(p.name for p in params)
    scope = _Scope(predicates, frozenset(constants), variables, functions=functions)
    pre: list[Atom] = []
    if ":precondition" in fields:
        pre = _conjunction(fields[":precondition"], what, scope)
    effect = _Effect([], [], [])
    if ":effect" in fields:
        _effect(fields[":effect"], what, scope, effect)
    return ActionSchema(
        name, params, tuple(pre), tuple(effect.add), tuple(effect.delete), tuple(effect.cost)
    )


def _sections(expr: Expr, what: str) -> dict[str, Expr]:
    out = {}
    for item in expr.items[2:]:
        if not isinstance(item, Expr) or not item.head().startswith(":"):
            line = item.line
            raise PddlError(f"{what} line {line}: expected a section like (:init ...)")
        out.setdefault(item.head(), item)
    return out


def parse_problem(text: str, domain: Domain | None = None) -> Problem:
    """Parse a problem whose goal is a conjunction of positive atoms.  Given its domain,
    every type, predicate and object it names is checked where it is written."""
    what = "problem"
    expr = read_sexpr(text, what)
    name = _check_define(expr, "problem", what)
    sections = _sections(expr, what)
    if ":domain" not in sections:
        raise PddlError(f"{what}: missing (:domain NAME)")
    domain_syms = _symbols(sections[":domain"], what)
    if len(domain_syms) != 2:
        raise PddlError(f"{what} line {sections[':domain'].line}: expected (:domain NAME)")
    if domain is not None and domain_syms[1].text != domain.name:
        raise PddlError(
            f"{_at(what, sections[':domain'])}: the problem is for domain "
            f"{domain_syms[1].text!r}, not {domain.name!r}"
        )
    objects: dict[str, str] = {}
    if ":objects" in sections:
        for t, sym in _typed_list(sections[":objects"].items[1:], what):
            if t.name in objects:
                raise PddlError(f"{what}: object {t.name!r} is declared twice")
            if domain is not None:
                _check_type(dict(domain.types), t.type, sym, what)
            objects[t.name] = t.type
    scope = None
    if domain is not None:
        types = {**domain.constants, **objects}
        scope = _Scope(
            dict(domain.predicates),
            frozenset(types),
            known="an object of the problem",
            typed=(domain, types),
        )
    if ":init" not in sections:
        raise PddlError(f"{what}: missing (:init ...)")
    init: list[Atom] = []
    values: dict[Atom, int] = {}
    for a in sections[":init"].items[1:]:
        if isinstance(a, Expr) and a.head() == "=":
            term, value = _function_value(a, what)
            if domain is not None and term.predicate not in domain.functions:
                raise PddlError(f"{_at(what, a)}: undeclared function {term.predicate!r}")
            values[term] = value
        else:
            init.append(_atom(a, what, scope))
    if ":goal" not in sections:
        raise PddlError(f"{what}: missing (:goal ...)")
    goal_expr = sections[":goal"]
    if len(goal_expr.items) != 2:
        raise PddlError(f"{what} line {goal_expr.line}: (:goal ...) takes exactly one formula")
    goal = _conjunction(goal_expr.items[1], what, scope)
    minimize_cost = ":metric" in sections and _metric(sections[":metric"], what)
    return Problem(
        name,
        domain_syms[1].text,
        objects,
        frozenset(init),
        tuple(goal),
        values=values,
        minimize_cost=minimize_cost,
    )


def _function_value(expr: Expr, what: str) -> tuple[Atom, int]:
    """Read `(= (f a b) N)` of the initial state."""
    if len(expr.items) != 3 or not isinstance(expr.items[1], Expr):
        raise PddlError(f"{_at(what, expr)}: expected (= (function args) number)")
    term = _symbols(expr.items[1], what)
    amount = expr.items[2]
    if not isinstance(amount, Sym) or not term:
        raise PddlError(f"{_at(what, expr)}: expected (= (function args) number)")
    return Atom(term[0].text, tuple(s.text for s in term[1:])), _cost_number(amount, what)


def _metric(expr: Expr, what: str) -> bool:
    """Read `(:metric minimize (total-cost))`, the one metric of :action-costs."""
    direction = expr.items[1] if len(expr.items) == 3 else None
    target = expr.items[2] if len(expr.items) == 3 else None
    if (
        isinstance(direction, Sym)
        and direction.text == "minimize"
        and isinstance(target, Expr)
        and [s.text for s in _symbols(target, what)] == [COST_FUNCTION]
    ):
        return True
    raise PddlError(f"{_at(what, expr)}: the only metric supported is minimize ({COST_FUNCTION})")


def parse_goal(text: str) -> tuple[Atom, ...]:
    """Parse a goal formula alone, such as `(and (on a b) (on b c))`."""
    return tuple(_conjunction(read_sexpr(text, "goal"), "goal"))
