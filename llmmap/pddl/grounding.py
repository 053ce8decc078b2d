"""Ground a lifted problem: the actions reachable from the initial state, as set operators."""

from __future__ import annotations

from collections import defaultdict
from collections.abc import Iterator, Mapping
from dataclasses import dataclass

from llmmap.errors import PddlError
from llmmap.pddl.model import ActionSchema, Atom, Domain, Problem

AGENT_TYPE = "hand"


@dataclass(frozen=True)
class GroundAction:
    """An operator: which hands it occupies, what it needs, adds and deletes."""

    name: str
    args: tuple[str, ...]
    hands: tuple[str, ...]
    pre: frozenset[Atom]
    add: frozenset[Atom]
    delete: frozenset[Atom]

    def __str__(self) -> str:
        return "(" + " ".join((self.name, *self.args)) + ")"

    def applicable(self, state: frozenset[Atom]) -> bool:
        return self.pre <= state

    def apply(self, state: frozenset[Atom]) -> frozenset[Atom]:
        return (state - self.delete) | self.add


@dataclass(frozen=True)
class GroundTask:
    """A grounded problem: reachable actions, initial state and goal atoms."""

    actions: tuple[GroundAction, ...]
    init: frozenset[Atom]
    goal: frozenset[Atom]
    hands: tuple[str, ...]

    @property
    def facts(self) -> frozenset[Atom]:
        out = set(self.init) | set(self.goal)
        for a in self.actions:
            out |= a.pre | a.add | a.delete
        return frozenset(out)


def instantiate(
    domain: Domain, objects: Mapping[str, str], schema: ActionSchema, args: tuple[str, ...]
) -> GroundAction:
    """Bind a schema to arguments, checking arity, names and types."""
    if len(args) != len(schema.params):
        names = " ".join(f"{p.name} - {p.type}" for p in schema.params)
        raise PddlError(
            f"{schema.name} takes {len(schema.params)} arguments ({names}), got {len(args)}"
        )
    for arg, param in zip(args, schema.params, strict=True):
        if arg not in objects:
            raise PddlError(f"({schema.name} {' '.join(args)}): unknown object {arg!r}")
        if not domain.is_subtype(objects[arg], param.type):
            raise PddlError(
                f"({schema.name} {' '.join(args)}): {arg!r} has type {objects[arg]}, "
                f"{param.name} needs type {param.type}"
            )
    binding = {p.name: a for p, a in zip(schema.params, args, strict=True)}
    return _ground(domain, objects, schema, binding)


@dataclass(frozen=True)
class _HandSlots:
    """Which of a schema's parameters are hands, and which hands it names as constants."""

    params: tuple[str, ...]
    constants: frozenset[str]

    @classmethod
    def of(cls, domain: Domain, objects: Mapping[str, str], schema: ActionSchema) -> _HandSlots:
        atoms = (*schema.precondition, *schema.add, *schema.delete)
        return cls(
            params=tuple(p.name for p in schema.params if domain.is_subtype(p.type, AGENT_TYPE)),
            constants=frozenset(
                arg
                for atom in atoms
                for arg in atom.args
                if not arg.startswith("?") and domain.is_subtype(objects.get(arg, ""), AGENT_TYPE)
            ),
        )


def _ground(
    domain: Domain,
    objects: Mapping[str, str],
    schema: ActionSchema,
    binding: Mapping[str, str],
    slots: _HandSlots | None = None,
) -> GroundAction:
    slots = slots or _HandSlots.of(domain, objects, schema)
    pre = frozenset(a.substitute(binding) for a in schema.precondition)
    add = frozenset(a.substitute(binding) for a in schema.add)
    delete = frozenset(a.substitute(binding) for a in schema.delete) - add
    hands = tuple(sorted({binding[p] for p in slots.params} | slots.constants))
    args = tuple(binding[p.name] for p in schema.params)
    return GroundAction(schema.name, args, hands, pre, add, delete)


def ground(domain: Domain, problem: Problem) -> GroundTask:
    """Return the task with every action reachable in the delete relaxation."""
    objects = problem.all_objects(domain)
    by_type: dict[str, list[str]] = defaultdict(list)
    for name, typ in objects.items():
        for t in domain.types:
            if domain.is_subtype(typ, t):
                by_type[t].append(name)
    reached: set[Atom] = set(problem.init)
    actions: dict[tuple[str, tuple[str, ...]], GroundAction] = {}
    seen: set[tuple[str, tuple[str, ...]]] = set()
    slots = {name: _HandSlots.of(domain, objects, a) for name, a in domain.actions.items()}
    while True:
        facts_by_pred: dict[str, list[Atom]] = defaultdict(list)
        for fact in reached:
            facts_by_pred[fact.predicate].append(fact)
        before = len(reached)
        for schema in domain.actions.values():
            for binding in _bindings(domain, schema, facts_by_pred, by_type, objects):
                key = (schema.name, tuple(binding[p.name] for p in schema.params))
                if key in seen:
                    continue
                seen.add(key)
                action = _ground(domain, objects, schema, binding, slots[schema.name])
                # An action that changes nothing (a move from a point to itself) is never needed.
                if action.delete or not action.add <= action.pre:
                    actions[key] = action
                    reached |= action.add
        if len(reached) == before:
            break
    hands = tuple(sorted(by_type.get(AGENT_TYPE, [])))
    ordered = tuple(sorted(actions.values(), key=lambda a: (a.name, a.args)))
    return GroundTask(ordered, frozenset(problem.init), frozenset(problem.goal), hands)


def _bindings(
    domain: Domain,
    schema: ActionSchema,
    facts_by_pred: Mapping[str, list[Atom]],
    by_type: Mapping[str, list[str]],
    objects: Mapping[str, str],
) -> Iterator[dict[str, str]]:
    """Yield every parameter binding whose preconditions all hold among the facts."""
    types = {p.name: p.type for p in schema.params}

    def fits(var: str, value: str) -> bool:
        return value in objects and domain.is_subtype(objects[value], types[var])

    def match(atom: Atom, fact: Atom, binding: dict[str, str]) -> dict[str, str] | None:
        out = dict(binding)
        for term, value in zip(atom.args, fact.args, strict=True):
            if term.startswith("?"):
                bound = out.get(term)
                if bound is None:
                    if not fits(term, value):
                        return None
                    out[term] = value
                elif bound != value:
                    return None
            elif term != value:
                return None
        return out

    def extend(binding: dict[str, str], remaining: list[Atom]) -> Iterator[dict[str, str]]:
        if not remaining:
            free = [p.name for p in schema.params if p.name not in binding]
            yield from _by_type(binding, free, types, by_type)
            return
        # Join the atom with the most bound arguments first: it prunes the most.
        atom = max(
            remaining, key=lambda a: sum(t in binding or not t.startswith("?") for t in a.args)
        )
        rest = [a for a in remaining if a is not atom]
        for fact in facts_by_pred.get(atom.predicate, ()):
            if len(fact.args) == len(atom.args):
                extended = match(atom, fact, binding)
                if extended is not None:
                    yield from extend(extended, rest)

    yield from extend({}, list(schema.precondition))


def _by_type(
    binding: dict[str, str],
    free: list[str],
    types: Mapping[str, str],
    by_type: Mapping[str, list[str]],
) -> Iterator[dict[str, str]]:
    if not free:
        yield binding
        return
    head, *tail = free
    for value in by_type.get(types[head], ()):
        yield from _by_type({**binding, head: value}, tail, types, by_type)
