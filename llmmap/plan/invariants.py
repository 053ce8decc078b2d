"""Fact groups of which at most one, or exactly one, holds in every reachable state.

A lifted synthesis after Helmert (2009, "Concise finite-domain representations for PDDL
planning tasks"): a candidate picks, for a few predicates, which arguments name the group
(its parameters) and which one argument, if any, is counted.  For every binding of the
parameters the atoms that match form one group, e.g. {available(h), lifting(*, h)} per hand.
A candidate is an invariant when it holds initially and every action schema that adds an
atom of a group also requires and deletes one of the same group; when a schema fails that
way, the candidate is retried with the predicate of what the schema does delete.  Checking
schemas, not ground actions, keeps the cost independent of the problem's size.
"""

from __future__ import annotations

from collections import defaultdict
from collections.abc import Iterable, Iterator, Sequence
from dataclasses import dataclass
from functools import cached_property
from itertools import permutations

from llmmap.pddl.grounding import GroundAction, GroundTask
from llmmap.pddl.model import ActionSchema, Atom, Domain
from llmmap.plan.relaxed import relaxed_layers

COUNTED = -1
MAX_CANDIDATES = 500  # the search ends far sooner on every domain seen; this only bounds it

Part = tuple[str, tuple[int, ...]]  # predicate; per argument its parameter number or COUNTED


@dataclass(frozen=True)
class Invariant:
    parts: frozenset[Part]
    arity: int

    def order(self, predicate: str) -> tuple[int, ...] | None:
        return next((o for p, o in self.parts if p == predicate), None)

    def key(self, atom: Atom) -> tuple[str, ...] | None:
        """Return the parameters of the group the atom belongs to, or None if it is in none."""
        found = self._positions.get(atom.predicate)
        if found is None or found[0] != len(atom.args):
            return None
        return tuple(map(atom.args.__getitem__, found[1]))

    @cached_property
    def _positions(self) -> dict[str, tuple[int, tuple[int, ...]]]:
        """Per predicate, the arity of its atoms and the argument positions of the group's
        parameters: key() runs for every fact and atom many times over."""
        out: dict[str, tuple[int, tuple[int, ...]]] = {}
        for p, o in self.parts:
            out.setdefault(p, (len(o), tuple(o.index(j) for j in range(self.arity))))
        return out


@dataclass(frozen=True)
class FactGroup:
    facts: frozenset[Atom]
    exactly_one: bool


def _is_var(term: str) -> bool:
    return term.startswith("?")


def _unify(xs: tuple[str, ...], ys: tuple[str, ...]) -> dict[str, str] | None:
    """Return a substitution making the two term tuples equal, or None if constants clash."""
    sub: dict[str, str] = {}

    def find(t: str) -> str:
        while t in sub:
            t = sub[t]
        return t

    for x, y in zip(xs, ys, strict=True):
        x, y = find(x), find(y)
        if x == y:
            continue
        if _is_var(x):
            sub[x] = y
        elif _is_var(y):
            sub[y] = x
        else:
            return None
    return {t: find(t) for t in sub}


def _apply(atom: Atom, sub: dict[str, str]) -> Atom:
    return atom.substitute(sub)


def _surely_distinct(a: Atom, b: Atom) -> bool:
    """Return whether two lifted atoms differ under every binding."""
    if a.predicate != b.predicate:
        return True
    pairs = zip(a.args, b.args, strict=True)
    return any(x != y and not _is_var(x) and not _is_var(y) for x, y in pairs)


def _contradictory(inv: Invariant, pre: Iterable[Atom]) -> bool:
    """Return whether a precondition puts two surely distinct atoms in one group: no state
    where the candidate holds lets such an action fire, so it cannot break the candidate."""
    seen: dict[tuple[str, ...], list[Atom]] = defaultdict(list)
    for atom in pre:
        key = inv.key(atom)
        if key is None:
            continue
        if any(_surely_distinct(atom, other) for other in seen[key]):
            return True
        seen[key].append(atom)
    return False


class _Reject(Exception):
    """The candidate fails and no refinement can mend it."""


def _unbalanced_add(inv: Invariant, schema: ActionSchema) -> Atom | None:
    """Return an added atom that may join a group without one of its atoms going, or None."""
    pre, deleted = set(schema.precondition), set(schema.delete)
    for e in schema.add:
        key = inv.key(e)
        if key is None or e in pre:
            continue
        # A required atom of the same group that is deleted was the group's only true atom.
        if not any(d in deleted and inv.key(d) == key for d in pre):
            return e
    return None


def _adds_two(inv: Invariant, schema: ActionSchema) -> bool:
    """Return whether the schema may add two distinct atoms to one group."""
    adds = [e for e in schema.add if inv.key(e) is not None]
    for i, e in enumerate(adds):
        for e2 in adds[i + 1 :]:
            sub = _unify(inv.key(e), inv.key(e2))  # type: ignore[arg-type]
            if sub is None or _apply(e, sub) == _apply(e2, sub):
                continue
            if not _contradictory(inv, (_apply(p, sub) for p in schema.precondition)):
                return True
    return False


def _refinements(inv: Invariant, schema: ActionSchema, added: Atom) -> Iterator[Invariant]:
    """Yield the candidates that also count a required, deleted atom in the added atom's group."""
    key = inv.key(added)
    assert key is not None
    known = {p for p, _ in inv.parts}
    deleted = set(schema.delete)
    for d in schema.precondition:
        if d not in deleted or d.predicate in known or len(d.args) - inv.arity not in (0, 1):
            continue
        for positions in permutations(range(len(d.args)), inv.arity):
            if any(d.args[i] != v for i, v in zip(positions, key, strict=True)):
                continue
            order = [COUNTED] * len(d.args)
            for j, i in enumerate(positions):
                order[i] = j
            yield Invariant(inv.parts | {(d.predicate, tuple(order))}, inv.arity)


def _exactly_one(inv: Invariant, schemas: Iterable[ActionSchema]) -> bool:
    """Return whether every schema that deletes an atom of a group adds one to the same group."""
    for s in schemas:
        for d in s.delete:
            key = inv.key(d)
            if key is not None and not any(inv.key(e) == key for e in s.add):
                return False
    return True


def _holds_initially(inv: Invariant, init: Iterable[Atom]) -> bool:
    seen: set[tuple[str, ...]] = set()
    for atom in init:
        key = inv.key(atom)
        if key is not None:
            if key in seen:
                return False
            seen.add(key)
    return True


def _first_failure(
    inv: Invariant, schemas: Sequence[ActionSchema]
) -> tuple[ActionSchema, Atom] | None:
    """Return a schema and an atom it adds unbalanced; raise _Reject if the candidate fails in
    a way no refinement mends.  Unbalanced adds come first: the refinement they ask for may be
    what shows that two adds never share a group."""
    for s in schemas:
        added = _unbalanced_add(inv, s)
        if added is not None:
            return s, added
    if any(_adds_two(inv, s) for s in schemas):
        raise _Reject
    return None


def synthesise(
    schemas: Iterable[ActionSchema], init: Iterable[Atom]
) -> list[tuple[Invariant, bool]]:
    """Return the invariants over the given schemas, each with whether it is exactly-one."""
    schemas = list(schemas)
    init = list(init)
    fluents: dict[str, int] = {}
    for s in schemas:
        for atom in (*s.add, *s.delete):
            fluents[atom.predicate] = len(atom.args)
    queue: list[Invariant] = []
    for pred, n in sorted(fluents.items()):
        for counted in (None, *range(n)):
            order = tuple(
                COUNTED if i == counted else i - (counted is not None and i > counted)
                for i in range(n)
            )
            queue.append(Invariant(frozenset({(pred, order)}), n - (counted is not None)))
    seen = set(queue)
    found: list[tuple[Invariant, bool]] = []
    while queue and len(seen) <= MAX_CANDIDATES:
        inv = queue.pop(0)
        try:
            failure = _first_failure(inv, schemas)
        except _Reject:
            continue
        if failure is None:
            if _holds_initially(inv, init):
                found.append((inv, _exactly_one(inv, schemas)))
            continue
        for refined in _refinements(inv, *failure):
            if refined not in seen:
                seen.add(refined)
                queue.append(refined)
    return found


def fact_groups(domain: Domain, task: GroundTask) -> tuple[FactGroup, ...]:
    """Return the maximal fact groups of the task with two or more facts.

    Only schemas with a ground action in the task are checked: the others can never fire."""
    used = {a.name for a in task.actions}
    schemas = [s for name, s in domain.actions.items() if name in used]
    by_predicate: dict[tuple[str, int], list[Atom]] = defaultdict(list)
    for f in task.facts:
        by_predicate[f.predicate, len(f.args)].append(f)
    groups: dict[frozenset[Atom], bool] = {}
    for inv, exact in synthesise(schemas, task.init):
        for group in _members(inv, by_predicate):
            if len(group) > 1:
                g = frozenset(group)
                eo = exact and len(g & task.init) == 1
                groups[g] = groups.get(g, False) or eo
    # A group holding at most one fact, over a subgroup that always holds one, holds exactly one.
    maximal = {
        g: exact or any(groups[sub] for sub in groups if sub < g)
        for g, exact in groups.items()
        if not any(g < other for other in groups)
    }
    return tuple(FactGroup(g, maximal[g]) for g in sorted(maximal, key=sorted))


def _members(
    inv: Invariant, by_predicate: dict[tuple[str, int], list[Atom]]
) -> Iterable[list[Atom]]:
    """Return the facts of each group of the invariant: only the facts of its predicates are
    looked at, each keyed as Invariant.key does."""
    members: dict[tuple[str, ...] | None, list[Atom]] = defaultdict(list)
    for predicate, order in inv.parts:
        for f in by_predicate.get((predicate, len(order)), ()):
            members[inv.key(f)].append(f)
    return members.values()


def prune(domain: Domain, task: GroundTask) -> tuple[GroundTask, tuple[FactGroup, ...]]:
    """Drop actions that no reachable state allows, until no more go; return the task and its
    groups.

    An action whose precondition holds two facts of one group never fires; without it some
    facts may become unreachable, some schemas unused, and more candidates invariant."""
    reachable = False  # whether every action is known to be reachable in the delete relaxation
    while True:
        groups = fact_groups(domain, task)
        member_of: dict[Atom, int] = defaultdict(int)  # a fact's groups, as a bitmask
        for i, g in enumerate(groups):
            for f in g.facts:
                member_of[f] |= 1 << i
        alive = [a for a in task.actions if not _two_in_a_group(a, member_of)]
        if reachable and len(alive) == len(task.actions):
            return task, groups  # nothing dropped: the relaxation would keep every action
        layers = relaxed_layers(alive, task.init)
        kept = tuple(a for i, a in enumerate(alive) if i in layers.action_layer)
        if len(kept) == len(task.actions):
            return task, groups
        task = GroundTask(kept, task.init, task.goal, task.hands)
        reachable = True


def _two_in_a_group(action: GroundAction, member_of: dict[Atom, int]) -> bool:
    seen = 0
    for f in action.pre:
        groups = member_of.get(f, 0)
        if seen & groups:
            return True
        seen |= groups
    return False
