"""Ground a lifted problem: the actions reachable from the initial state, as set operators."""

from __future__ import annotations

import gc
from collections import defaultdict, deque
from collections.abc import Callable, Iterable, Iterator, Mapping, Sequence, Set
from contextlib import contextmanager
from dataclasses import dataclass, field
from functools import cached_property, lru_cache, partial
from itertools import product
from operator import itemgetter

from llmmap.errors import PddlError
from llmmap.pddl.model import AGENT_TYPE, ActionSchema, Atom, Domain, Problem

__all__ = ["AGENT_TYPE", "GroundAction", "GroundTask", "apply_step", "ground", "instantiate"]


@dataclass(frozen=True, slots=True)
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


def apply_step(state: frozenset[Atom], step: Iterable[GroundAction]) -> frozenset[Atom]:
    """Return the state after one step of actions done at once: every delete, then every add."""
    actions = list(step)
    deleted = frozenset().union(*(a.delete for a in actions))
    return (state - deleted) | frozenset().union(*(a.add for a in actions))


@dataclass(frozen=True)
class GroundTask:
    """A grounded problem: reachable actions, initial state and goal atoms."""

    actions: tuple[GroundAction, ...]
    init: frozenset[Atom]
    goal: frozenset[Atom]
    hands: tuple[str, ...]

    @cached_property
    def facts(self) -> frozenset[Atom]:
        """Every fact the task mentions; cached, as pruning and h^2 both ask for it."""
        out = set(self.init)
        out.update(self.goal)
        for a in self.actions:
            out.update(a.pre, a.add, a.delete)
        return frozenset(out)

    @cached_property
    def fluents(self) -> frozenset[Atom]:
        """The facts some action adds or deletes; cached, as the planners ask for it often."""
        out: set[Atom] = set()
        for a in self.actions:
            out.update(a.add, a.delete)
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
            params=tuple(
                p.name for p in schema.params if domain.is_subtype(p.type, domain.agent_type)
            ),
            constants=frozenset(
                arg
                for atom in atoms
                for arg in atom.args
                if not arg.startswith("?")
                and domain.is_subtype(objects.get(arg, ""), domain.agent_type)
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
    hands = _hands_in_order([binding[p] for p in slots.params], slots.constants)
    args = tuple(binding[p.name] for p in schema.params)
    return GroundAction(schema.name, args, hands, pre, add, delete)


def _hands_in_order(bound: Sequence[str], constants: frozenset[str]) -> tuple[str, ...]:
    """The hands an action occupies: its hand parameters in their order (a joint skill's ?h1
    then ?h2), then the hand constants it names, each once."""
    return tuple(dict.fromkeys([*bound, *sorted(constants)]))


def ground(domain: Domain, problem: Problem) -> GroundTask:
    """Return the task with every action reachable in the delete relaxation.

    Semi-naive: each newly reached fact is joined, in every precondition it can match, with
    the facts reached before it, so no binding is searched for twice."""
    objects = problem.all_objects(domain)
    of_type: dict[str, frozenset[str]] = {}
    schemas = [_CompiledSchema.of(domain, objects, s, of_type) for s in domain.actions.values()]
    index = _FactIndex()
    triggers: dict[str, list[tuple[_CompiledSchema, _Trigger]]] = defaultdict(list)
    for schema in schemas:
        for trigger in schema.triggers(index):
            triggers[trigger.predicate].append((schema, trigger))
    reached: set[Atom] = set(problem.init)
    queue = deque(reached)
    intern = _Pool({f: f for f in (*problem.init, *problem.goal)}).__getitem__
    actions: dict[tuple[str, tuple[str, ...]], GroundAction] = {}

    def fire(schema: _CompiledSchema, row: list) -> None:
        key = (schema.name, tuple(row[: schema.arity]))
        if key in actions:
            return
        action = actions[key] = schema.instantiate(row, intern)
        for f in action.add - reached:
            reached.add(f)
            queue.append(f)

    with _gc_paused():
        for schema in schemas:
            if not schema.pre:
                schema.join(schema.start_plan(index), 0, list(schema.row), fire)
        while queue:
            fact = queue.popleft()
            index.add(fact)
            for schema, trigger in triggers.get(fact.predicate, ()):
                row = schema.bind(trigger, fact)
                if row is not None:
                    schema.join(trigger.plan, 0, row, fire)
    # An action that changes nothing (a move from a point to itself) is never needed.
    # Sorted by name and arguments: the keys, which are unique.
    ordered = tuple(
        a for _, a in sorted(actions.items(), key=itemgetter(0)) if a.delete or not a.add <= a.pre
    )
    hands = tuple(sorted(o for o, t in objects.items() if domain.is_subtype(t, domain.agent_type)))
    return GroundTask(ordered, frozenset(problem.init), frozenset(problem.goal), hands)


@contextmanager
def _gc_paused() -> Iterator[None]:
    """Pause the cyclic garbage collector: grounding makes many objects and no cycles, so its
    passes over them would find nothing."""
    was_enabled = gc.isenabled()
    gc.disable()
    try:
        yield
    finally:
        if was_enabled:
            gc.enable()


# Atom(...) runs NamedTuple's __new__ in Python; this makes the same tuple in C.
_atom = partial(tuple.__new__, Atom)

# Takes some items of a row, or of a fact's arguments, as a dictionary key.
_Picker = Callable[[Sequence[str]], object]


def _picker(indices: Sequence[int]) -> _Picker:
    """Return a function taking the items at the indices: one item, a tuple, or () for none.
    Both sides of a lookup use pickers of the same length, so their keys agree."""
    return itemgetter(*indices) if indices else _nothing


def _nothing(_: Sequence[str]) -> tuple[()]:
    return ()


def _tuple_picker(indices: Sequence[int]) -> Callable[[Sequence[str]], tuple[str, ...]]:
    """Return a function taking the items at the indices as a tuple, even for one item."""
    if len(indices) == 1:
        i = indices[0]
        return lambda row: (row[i],)
    return _picker(indices)  # type: ignore[return-value]


_Table = dict[object, list[tuple[str, ...]]]
_Atoms = tuple[tuple[str, Callable[[Sequence[str]], tuple[str, ...]]], ...]


class _FactIndex:
    """Reached facts' arguments by predicate and their values at some positions: one table
    for each lookup the join plans make."""

    def __init__(self) -> None:
        self._tables: dict[tuple[str, int, tuple[int, ...]], _Table] = {}
        self._by_shape: dict[tuple[str, int], list[tuple[_Picker, _Table]]] = defaultdict(list)

    def table(self, predicate: str, arity: int, positions: tuple[int, ...]) -> _Table:
        """Return the table of the facts by their values at the positions, filled from now."""
        key = (predicate, arity, positions)
        if key not in self._tables:
            self._tables[key] = {}
            self._by_shape[predicate, arity].append((_picker(positions), self._tables[key]))
        return self._tables[key]

    def add(self, fact: Atom) -> None:
        args = fact.args
        for pick, table in self._by_shape.get((fact.predicate, len(args)), ()):
            key = pick(args)
            if key in table:
                table[key].append(args)
            else:
                table[key] = [args]


@dataclass(frozen=True)
class _Template:
    """A schema atom over row slots: the row holds the parameters' values by position, then
    the constants the schema names."""

    predicate: str
    slots: tuple[int, ...]
    args: Callable[[Sequence[str]], tuple[str, ...]]  # the atom's arguments from a full row

    @classmethod
    def of(cls, predicate: str, slots: tuple[int, ...]) -> _Template:
        return cls(predicate, slots, _tuple_picker(slots))


@dataclass(frozen=True)
class _Match:
    """How a fact's arguments extend a row; each pair is (argument position, row slot)."""

    new: tuple[tuple[int, int], ...]  # slots the fact binds, each checked against its type
    checks: tuple[tuple[int, int], ...]  # slots bound before, which the fact must agree with

    @classmethod
    def of(cls, slots: tuple[int, ...], bound: Set[int], looked_up: bool) -> _Match:
        """Match an atom over the slots into a row with the bound slots; when the fact was
        looked up by their values, they agree already."""
        new: list[tuple[int, int]] = []
        checks: list[tuple[int, int]] = []
        for pos, slot in enumerate(slots):
            if slot in bound:
                if not looked_up:
                    checks.append((pos, slot))
            elif any(s == slot for _, s in new):
                checks.append((pos, slot))
            else:
                new.append((pos, slot))
        return cls(tuple(new), tuple(checks))

    def extend(self, args: tuple[str, ...], row: list, allowed: tuple[frozenset[str], ...]) -> bool:
        """Write the fact's values into the row; return whether the fact fits it."""
        for pos, slot in self.new:
            value = args[pos]
            if value not in allowed[slot]:
                return False
            row[slot] = value
        # Most atoms repeat no slot: skip making the generator then.
        return not self.checks or all(args[pos] == row[slot] for pos, slot in self.checks)


@dataclass(frozen=True)
class _Step:
    """One precondition of a join: its facts looked up by the slots bound before it, so only
    the slots it binds are left to check."""

    key: _Picker  # the row's values at those slots
    table: _Table  # facts' arguments by their values at the same argument positions
    match: _Match


@dataclass(frozen=True)
class _Trigger:
    """A precondition a newly reached fact may match, and the plan joining the others."""

    predicate: str
    arity: int
    match: _Match
    plan: tuple[_Step, ...]


@dataclass(frozen=True)
class _CompiledSchema:
    """An action schema with parameters by position, for joining and instantiating fast."""

    name: str
    arity: int
    row: tuple[str | None, ...]  # unbound: None for each parameter, then the constants
    allowed: tuple[frozenset[str], ...]  # per slot, the objects it admits
    free: tuple[tuple[int, tuple[str, ...]], ...]  # parameters in no precondition, and objects
    pre: tuple[_Template, ...]
    # Per atom of the precondition, add and delete effects, its predicate and the picker of
    # its arguments from a full row: what instantiating reads for every action.
    pre_atoms: _Atoms
    add_atoms: _Atoms
    delete_atoms: _Atoms
    hand_args: Callable[[Sequence[str]], tuple[str, ...]]  # the hand parameters' values
    hand_constants: frozenset[str]
    # The values of the slots that the add effects, and the delete effects less the adds,
    # depend on: many actions share them (a move's from-point changes neither), so each set
    # is made once per grounding and shared.
    add_key: _Picker
    delete_key: _Picker
    add_sets: dict[object, frozenset[Atom]] = field(default_factory=dict, compare=False)
    delete_sets: dict[object, frozenset[Atom]] = field(default_factory=dict, compare=False)

    @classmethod
    def of(
        cls,
        domain: Domain,
        objects: Mapping[str, str],
        schema: ActionSchema,
        of_type: dict[str, frozenset[str]],
    ) -> _CompiledSchema:
        """Compile the schema; `of_type` holds the objects of each type, filled as needed
        and shared by the schemas of one grounding."""
        atoms = (*schema.precondition, *schema.add, *schema.delete)
        constants = tuple(dict.fromkeys(t for a in atoms for t in a.args if not t.startswith("?")))
        slot = {p.name: i for i, p in enumerate(schema.params)}
        slot.update((c, len(schema.params) + i) for i, c in enumerate(constants))

        def compile_atoms(atoms: tuple[Atom, ...]) -> tuple[_Template, ...]:
            return tuple(_Template.of(a.predicate, tuple(slot[t] for t in a.args)) for a in atoms)

        def parts(templates: tuple[_Template, ...]) -> _Atoms:
            return tuple((t.predicate, t.args) for t in templates)

        for p in schema.params:
            if p.type not in of_type:
                of_type[p.type] = frozenset(
                    o for o, t in objects.items() if domain.is_subtype(t, p.type)
                )
        allowed = tuple(of_type[p.type] for p in schema.params)
        pre = compile_atoms(schema.precondition)
        add = compile_atoms(schema.add)
        delete = compile_atoms(schema.delete)
        in_pre = {s for t in pre for s in t.slots}
        hands = _HandSlots.of(domain, objects, schema)

        def key(templates: tuple[_Template, ...]) -> _Picker:
            return _picker(sorted({s for t in templates for s in t.slots}))
        return cls(
            name=schema.name,
            arity=len(schema.params),
            row=(None,) * len(schema.params) + constants,
            allowed=allowed + tuple(frozenset({c}) for c in constants),
            free=tuple(
                (i, tuple(sorted(allowed[i]))) for i in range(len(allowed)) if i not in in_pre
            ),
            pre=pre,
            pre_atoms=parts(pre),
            add_atoms=parts(add),
            delete_atoms=parts(delete),
            hand_args=_tuple_picker([slot[p] for p in hands.params]),
            hand_constants=hands.constants,
            add_key=key(add),
            delete_key=key(add + delete),
        )

    def triggers(self, index: _FactIndex) -> list[_Trigger]:
        """Return, for each precondition, how a fact matching it starts a join."""
        constants = frozenset(range(self.arity, len(self.row)))
        out = []
        for k, t in enumerate(self.pre):
            match = _Match.of(t.slots, constants, looked_up=False)
            out.append(_Trigger(t.predicate, len(t.slots), match, self._plan(k, index)))
        return out

    def start_plan(self, index: _FactIndex) -> tuple[_Step, ...]:
        """Return the plan joining every precondition into an unbound row."""
        return self._plan(None, index)

    def _plan(self, first: int | None, index: _FactIndex) -> tuple[_Step, ...]:
        """Return the plan joining the preconditions but the first into a row that has it."""
        constants = frozenset(range(self.arity, len(self.row)))
        order = _join_order(tuple(t.slots for t in self.pre), first, constants)
        plan = []
        for k, positions, key, match in order:
            t = self.pre[k]
            plan.append(_Step(key, index.table(t.predicate, len(t.slots), positions), match))
        return tuple(plan)

    def bind(self, trigger: _Trigger, fact: Atom) -> list | None:
        """Return a row with the trigger's slots bound to the fact, or None if it does not fit."""
        if len(fact.args) != trigger.arity:
            return None
        row = list(self.row)
        return row if trigger.match.extend(fact.args, row, self.allowed) else None

    def join(self, plan: tuple[_Step, ...], depth: int, row: list, emit: _Emit) -> None:
        """Emit every completion of the row that meets the plan's preconditions from the depth
        on.  The row is written in place: a slot bound at some depth is only read deeper."""
        if depth == len(plan):
            self._complete(row, emit)
            return
        step = plan[depth]
        match, allowed = step.match, self.allowed
        for args in step.table.get(step.key(row), ()):
            if match.extend(args, row, allowed):
                self.join(plan, depth + 1, row, emit)

    def _complete(self, row: list, emit: _Emit) -> None:
        """Bind the parameters no precondition mentions to every object of their type."""
        if not self.free:
            emit(self, row)
            return
        slots = [i for i, _ in self.free]
        for values in product(*(objs for _, objs in self.free)):
            for i, value in zip(slots, values, strict=True):
                row[i] = value
            emit(self, row)

    def instantiate(self, row: Sequence[str], intern: _Intern) -> GroundAction:
        """Return the action of a full row: the parameters' values, then the constants."""
        # The pool takes a plain (predicate, arguments) tuple, equal to the Atom it returns.
        pre = frozenset([intern((p, args(row))) for p, args in self.pre_atoms])
        key = self.add_key(row)
        add = self.add_sets.get(key)
        if add is None:
            add = self.add_sets[key] = frozenset([intern((p, a(row))) for p, a in self.add_atoms])
        key = self.delete_key(row)
        delete = self.delete_sets.get(key)
        if delete is None:
            deleted = frozenset([intern((p, a(row))) for p, a in self.delete_atoms])
            delete = self.delete_sets[key] = deleted - add
        hands = self.hand_args(row)
        if self.hand_constants or len(hands) > 1:
            hands = _hands_in_order(hands, self.hand_constants)
        return GroundAction(self.name, tuple(row[: self.arity]), hands, pre, add, delete)


# Returns the one atom kept for all that are equal to the (predicate, arguments) given.
_Intern = Callable[[tuple[str, tuple[str, ...]]], Atom]


class _Pool(dict[tuple[str, tuple[str, ...]], Atom]):
    """One object per fact: the planner looks facts up in dictionaries many times over, and a
    key that is the very object stored compares equal at once.  Looking a (predicate,
    arguments) pair up keeps it as an Atom if no equal one is kept yet; a pair and its Atom
    are equal and hash alike."""

    def __missing__(self, key: tuple[str, tuple[str, ...]]) -> Atom:
        atom = self[key] = _atom(key)
        return atom


@lru_cache(maxsize=1024)
def _join_order(
    pre: tuple[tuple[int, ...], ...], first: int | None, constants: frozenset[int]
) -> tuple[tuple[int, tuple[int, ...], _Picker, _Match], ...]:
    """Order the preconditions, given by their slots, for joining into a row where the
    constants' slots and those of the first precondition are bound: each time the one with
    the most bound slots, as it prunes the most.  Which slots are bound depends only on the
    order, so it is fixed before any fact is seen, and the same for every problem.

    Return for each step the precondition's number, its argument positions bound before it,
    the picker of their slots from a row, and how a fact looked up by them matches."""
    bound = set(constants)
    if first is not None:
        bound.update(pre[first])
    todo = [k for k in range(len(pre)) if k != first]
    out = []
    while todo:
        k = todo.pop(max(range(len(todo)), key=lambda j: len(bound.intersection(pre[todo[j]]))))
        known = [(pos, s) for pos, s in enumerate(pre[k]) if s in bound]
        positions = tuple(pos for pos, _ in known)
        match = _Match.of(pre[k], bound, looked_up=True)
        out.append((k, positions, _picker([s for _, s in known]), match))
        bound.update(pre[k])
    return tuple(out)


# Called with a schema and a full row for each binding a join finds.
_Emit = Callable[[_CompiledSchema, list], None]
