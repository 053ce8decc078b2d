"""Ground a lifted problem: the actions reachable from the initial state, as set operators."""

from __future__ import annotations

from collections import defaultdict, deque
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
    """Return the task with every action reachable in the delete relaxation.

    Semi-naive: each newly reached fact is joined, in every precondition it can match, with
    the facts reached before it, so no binding is searched for twice."""
    objects = problem.all_objects(domain)
    schemas = [_CompiledSchema.of(domain, objects, s) for s in domain.actions.values()]
    triggers: dict[str, list[tuple[_CompiledSchema, int]]] = defaultdict(list)
    for schema in schemas:
        for k, atom in enumerate(schema.pre):
            triggers[atom.predicate].append((schema, k))
    index = _FactIndex()
    reached: set[Atom] = set(problem.init)
    queue = deque(reached)
    actions: dict[tuple[str, tuple[str, ...]], GroundAction] = {}
    seen: set[tuple[str, tuple[str, ...]]] = set()

    def fire(schema: _CompiledSchema, values: tuple[str, ...]) -> None:
        key = (schema.name, values)
        if key in seen:
            return
        seen.add(key)
        action = schema.instantiate(values)
        # An action that changes nothing (a move from a point to itself) is never needed.
        if action.delete or not action.add <= action.pre:
            actions[key] = action
            for f in action.add - reached:
                reached.add(f)
                queue.append(f)

    for schema in schemas:
        if not schema.pre:
            for values in schema.join([None] * len(schema.params), index, ()):
                fire(schema, values)
    while queue:
        fact = queue.popleft()
        index.add(fact)
        for schema, k in triggers.get(fact.predicate, ()):
            start = schema.bind(schema.pre[k], fact, [None] * len(schema.params))
            if start is not None:
                rest = schema.pre[:k] + schema.pre[k + 1 :]
                for values in schema.join(start, index, rest):
                    fire(schema, values)
    hands = tuple(sorted(o for o, t in objects.items() if domain.is_subtype(t, AGENT_TYPE)))
    ordered = tuple(sorted(actions.values(), key=lambda a: (a.name, a.args)))
    return GroundTask(ordered, frozenset(problem.init), frozenset(problem.goal), hands)


class _FactIndex:
    """Reached facts by predicate, and by predicate, argument position and value."""

    def __init__(self) -> None:
        self.by_predicate: dict[str, list[Atom]] = defaultdict(list)
        self.by_argument: dict[tuple[str, int, str], list[Atom]] = defaultdict(list)

    def add(self, fact: Atom) -> None:
        self.by_predicate[fact.predicate].append(fact)
        for i, value in enumerate(fact.args):
            self.by_argument[fact.predicate, i, value].append(fact)

    def candidates(self, predicate: str, bound: list[tuple[int, str]]) -> list[Atom]:
        """Return the facts of the predicate that may agree with the bound arguments: those of
        the most selective one."""
        if not bound:
            return self.by_predicate.get(predicate, [])
        return min(
            (self.by_argument.get((predicate, i, v), []) for i, v in bound),
            key=len,
        )


# A schema argument: a parameter's position, or a constant's name.
_Slot = int | str


@dataclass(frozen=True)
class _Template:
    predicate: str
    slots: tuple[_Slot, ...]

    def atom(self, values: tuple[str, ...]) -> Atom:
        return Atom(
            self.predicate, tuple(v if isinstance(v, str) else values[v] for v in self.slots)
        )


@dataclass(frozen=True)
class _CompiledSchema:
    """An action schema with parameters by position, for joining and instantiating fast."""

    name: str
    params: tuple[str, ...]
    allowed: tuple[frozenset[str], ...]  # the objects each parameter's type admits
    pre: tuple[_Template, ...]
    add: tuple[_Template, ...]
    delete: tuple[_Template, ...]
    hand_params: tuple[int, ...]
    hand_constants: frozenset[str]

    @classmethod
    def of(
        cls, domain: Domain, objects: Mapping[str, str], schema: ActionSchema
    ) -> _CompiledSchema:
        position = {p.name: i for i, p in enumerate(schema.params)}

        def compile_atoms(atoms: tuple[Atom, ...]) -> tuple[_Template, ...]:
            return tuple(
                _Template(a.predicate, tuple(position.get(t, t) for t in a.args)) for a in atoms
            )

        slots = _HandSlots.of(domain, objects, schema)
        return cls(
            name=schema.name,
            params=tuple(position),
            allowed=tuple(
                frozenset(o for o, t in objects.items() if domain.is_subtype(t, p.type))
                for p in schema.params
            ),
            pre=compile_atoms(schema.precondition),
            add=compile_atoms(schema.add),
            delete=compile_atoms(schema.delete),
            hand_params=tuple(position[p] for p in slots.params),
            hand_constants=slots.constants,
        )

    def bind(
        self, template: _Template, fact: Atom, values: list[str | None]
    ) -> list[str | None] | None:
        """Return the values extended so that the template matches the fact, or None."""
        if len(fact.args) != len(template.slots):
            return None
        out = values
        for slot, value in zip(template.slots, fact.args, strict=True):
            if isinstance(slot, str):
                if slot != value:
                    return None
            elif out[slot] is None:
                if value not in self.allowed[slot]:
                    return None
                if out is values:
                    out = list(values)
                out[slot] = value
            elif out[slot] != value:
                return None
        return out

    def join(
        self, values: list[str | None], index: _FactIndex, remaining: tuple[_Template, ...]
    ) -> Iterator[tuple[str, ...]]:
        """Yield every completion of the values that meets the remaining preconditions."""
        if not remaining:
            yield from self._complete(values, 0)
            return
        # Join the atom with the most bound arguments first: it prunes the most.
        best = max(
            range(len(remaining)),
            key=lambda k: sum(
                isinstance(s, str) or values[s] is not None for s in remaining[k].slots
            ),
        )
        template = remaining[best]
        rest = remaining[:best] + remaining[best + 1 :]
        bound = [
            (i, s if isinstance(s, str) else values[s])
            for i, s in enumerate(template.slots)
            if isinstance(s, str) or values[s] is not None
        ]
        for fact in index.candidates(template.predicate, bound):
            extended = self.bind(template, fact, values)
            if extended is not None:
                yield from self.join(extended, index, rest)

    def _complete(self, values: list[str | None], start: int) -> Iterator[tuple[str, ...]]:
        """Bind the parameters no precondition mentions to every object of their type."""
        for i in range(start, len(values)):
            if values[i] is None:
                for value in sorted(self.allowed[i]):
                    values2 = list(values)
                    values2[i] = value
                    yield from self._complete(values2, i + 1)
                return
        yield tuple(values)  # type: ignore[arg-type]

    def instantiate(self, values: tuple[str, ...]) -> GroundAction:
        pre = frozenset(t.atom(values) for t in self.pre)
        add = frozenset(t.atom(values) for t in self.add)
        delete = frozenset(t.atom(values) for t in self.delete) - add
        hands = tuple(sorted({values[i] for i in self.hand_params} | self.hand_constants))
        return GroundAction(self.name, values, hands, pre, add, delete)


def _bound_count(template: _Template, values: list[str | None]) -> int:
    return sum(isinstance(s, str) or values[s] is not None for s in template.slots)
