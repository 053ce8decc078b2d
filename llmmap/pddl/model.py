"""The typed PDDL model: STRIPS with typing, `either` types, constants and action costs."""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field
from typing import NamedTuple

ROOT_TYPE = "object"
# Objects of this type are agents by default: each does at most one action per step.
AGENT_TYPE = "hand"
COST_FUNCTION = "total-cost"
_EITHER = "(either "


def either_type(members: Iterable[str]) -> str:
    """Name the union of types as PDDL writes it, `(either a b)`, which is no type name."""
    return _EITHER + " ".join(members) + ")"


def either_members(typ: str) -> tuple[str, ...]:
    """Return the types a type name stands for: itself, or the members of `(either ...)`."""
    return tuple(typ[len(_EITHER) : -1].split()) if typ.startswith(_EITHER) else (typ,)


class Atom(NamedTuple):
    """A predicate applied to arguments: object names, or ?variables inside a schema.

    A tuple, not a dataclass: grounding and the planners hash and compare atoms millions of
    times, and a tuple does both in C."""

    predicate: str
    args: tuple[str, ...] = ()

    def __str__(self) -> str:
        return "(" + " ".join((self.predicate, *self.args)) + ")"

    def substitute(self, binding: Mapping[str, str]) -> Atom:
        """Return the atom with every variable replaced by its binding."""
        return Atom(self.predicate, tuple(binding.get(a, a) for a in self.args))


@dataclass(frozen=True)
class TypedName:
    """A name with its type: a parameter (?h - hand) or an object (apple - object)."""

    name: str
    type: str = ROOT_TYPE


@dataclass(frozen=True)
class Predicate:
    name: str
    params: tuple[TypedName, ...]

    @property
    def arity(self) -> int:
        return len(self.params)


@dataclass(frozen=True)
class ActionSchema:
    """A lifted action: parameters, positive preconditions, add and delete effects, and the
    terms its `(increase (total-cost) ...)` effects add: numbers, or function terms whose
    values the problem's initial state gives."""

    name: str
    params: tuple[TypedName, ...]
    precondition: tuple[Atom, ...]
    add: tuple[Atom, ...]
    delete: tuple[Atom, ...]
    cost: tuple[int | Atom, ...] = ()


@dataclass(frozen=True)
class Domain:
    name: str
    types: Mapping[str, str]  # type -> parent type; the root maps to itself
    constants: Mapping[str, str]  # constant -> type
    predicates: Mapping[str, Predicate]
    actions: Mapping[str, ActionSchema]
    requirements: tuple[str, ...] = ()

    # Types listed in (:types ...) without a parent. When `object` itself is listed among them,
    # as in the paper's (:types hand area point object), it names the things on the table
    # beside hands, areas and points, not everything: a hand is then no `object`.
    top_level: frozenset[str] = frozenset()
    functions: Mapping[str, Predicate] = field(default_factory=dict)  # numeric, of :functions
    # Not part of PDDL: which type's objects act as agents, one action each per step.
    agent_type: str = AGENT_TYPE

    @property
    def has_costs(self) -> bool:
        return any(a.cost for a in self.actions.values())

    def widened(self, typ: str) -> str:
        """Return the type itself, or for `(either a b)` the closest type above all members:
        what a writer for readers without `either` may put in a predicate's signature, where
        a wider type only allows atoms that no action makes."""
        members = either_members(typ)
        if len(members) == 1:
            return members[0]
        above = self._ancestors(members[0])
        return next(t for t in above if all(self.is_subtype(m, t) for m in members))

    def _ancestors(self, typ: str) -> list[str]:
        out = [typ]
        while out[-1] != ROOT_TYPE and out[-1] in self.types and len(out) <= len(self.types):
            out.append(self.types[out[-1]])
        return [*out, ROOT_TYPE]

    def is_subtype(self, sub: str, sup: str) -> bool:
        """Return whether type `sub` is `sup` (one of `sup`'s members, for an `either` type)
        or one of its descendants."""
        if sub.startswith(_EITHER):
            return all(self.is_subtype(member, sup) for member in either_members(sub))
        if sup.startswith(_EITHER):
            return any(self.is_subtype(sub, member) for member in either_members(sup))
        if sup == ROOT_TYPE and ROOT_TYPE in self.top_level:
            return self._under_object(sub)
        seen = set()
        while sub not in seen:
            if sub == sup:
                return True
            seen.add(sub)
            sub = self.types.get(sub, ROOT_TYPE)
        return sup == ROOT_TYPE

    def _under_object(self, sub: str) -> bool:
        seen = set()
        while sub not in seen and sub in self.types:
            if sub == ROOT_TYPE:
                return True
            if sub in self.top_level:
                return False
            seen.add(sub)
            sub = self.types[sub]
        return False


@dataclass(frozen=True)
class Problem:
    """A planning problem: objects, initial atoms and a conjunctive positive goal; the values
    of numeric functions (action costs) and whether total cost is to be minimised."""

    name: str
    domain_name: str
    objects: Mapping[str, str]  # object -> type
    init: frozenset[Atom]
    goal: tuple[Atom, ...]
    metadata: Mapping[str, str] = field(default_factory=dict)
    values: Mapping[Atom, int] = field(default_factory=dict)  # (= (f a b) N) of :init
    minimize_cost: bool = False  # (:metric minimize (total-cost))

    def all_objects(self, domain: Domain) -> dict[str, str]:
        """Return the problem's objects together with the domain's constants."""
        return {**domain.constants, **self.objects}
