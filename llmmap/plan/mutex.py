"""Pairs of facts that never hold together: h^2 reachability (Haslum and Geffner, 2000).

A pair of facts is reached when one action adds both, or adds one while the other can hold
alongside its whole precondition and is not deleted.  Pairs never reached are mutex in every
reachable state, so also in every state a ∀-step parallel plan passes through: its steps
serialise in any order.  Fact sets are bitmasks, which keeps the fixpoint fast in Python.
"""

from __future__ import annotations

from collections.abc import Iterable, Iterator, Set
from dataclasses import dataclass
from functools import cached_property, reduce
from operator import and_, or_

from llmmap.pddl.grounding import GroundTask
from llmmap.pddl.model import Atom


@dataclass(frozen=True)
class PairReach:
    """Which facts and pairs of facts h^2 reaches: `partners[i]` has bit j when facts i and j
    may hold together (bit i itself when fact i is reached)."""

    facts: tuple[Atom, ...]
    index: dict[Atom, int]
    partners: tuple[int, ...]
    # The task's actions (by number) whose precondition is consistent: those that may fire.
    applicable: tuple[int, ...] = ()

    def reached(self, fact: Atom) -> bool:
        i = self.index.get(fact)
        return i is not None and bool(self.partners[i] >> i & 1)

    def consistent(self, atoms: Iterable[Atom]) -> bool:
        """Return whether every fact and every pair of the atoms is reached."""
        ids = [self.index.get(a) for a in atoms]
        if None in ids:
            return False
        mask = _mask(ids)  # type: ignore[arg-type]
        # Every fact's partners hold the mask when all their intersection does.
        return reduce(and_, map(self.partners.__getitem__, ids), -1) & mask == mask

    def mask(self, atoms: Set[Atom]) -> int:
        # The atoms of a set have distinct bits, so their sum is their union: in C, and
        # several times faster than or-ing shifted ones.
        return sum(map(self._bit.__getitem__, atoms))

    def alongside(self, atoms: Iterable[Atom]) -> int:
        """Return the mask of facts that may hold together with all the atoms."""
        return reduce(and_, map(self._partners_of.__getitem__, atoms), -1)

    @cached_property
    def _bit(self) -> dict[Atom, int]:
        return {f: 1 << i for i, f in enumerate(self.facts)}

    @cached_property
    def _partners_of(self) -> dict[Atom, int]:
        return dict(zip(self.facts, self.partners, strict=True))

    def mutex_pairs(self, among: Iterable[Atom]) -> Iterator[tuple[Atom, Atom]]:
        """Yield each unreached pair of reached facts among the given ones, once."""
        ids = sorted(self.index[a] for a in among if self.reached(a))
        mask = _mask(ids)
        for i in ids:
            apart = mask & ~self.partners[i] & ((1 << i) - 1)
            while apart:
                low = apart & -apart
                yield self.facts[i], self.facts[low.bit_length() - 1]
                apart ^= low


def _mask(ids: Iterable[int]) -> int:
    return reduce(or_, map((1).__lshift__, ids), 0)  # 1 << i for each id, or-ed, in C


def pair_reach(task: GroundTask) -> PairReach:
    """Run h^2 from the initial state to its fixpoint."""
    facts = tuple(sorted(task.facts))
    index = {f: i for i, f in enumerate(facts)}
    bit = {f: 1 << i for i, f in enumerate(facts)}

    def ids(atoms: frozenset[Atom]) -> list[int]:
        return list(map(index.__getitem__, atoms))

    def mask(atoms: frozenset[Atom]) -> int:
        # The atoms of a set have distinct bits, so their sum is their union.
        return sum(map(bit.__getitem__, atoms))

    # Actions share their effect sets (grounding makes each once): number each set once.
    adds: dict[frozenset[Atom], tuple[list[int], int]] = {}
    deletes: dict[frozenset[Atom], int] = {}
    ops = []
    for a in task.actions:
        add = adds.get(a.add)
        if add is None:
            add = adds[a.add] = (ids(a.add), mask(a.add))
        deleted = deletes.get(a.delete)
        if deleted is None:
            deleted = deletes[a.delete] = mask(a.delete)
        ops.append((mask(a.pre), ids(a.pre), add[0], add[1], deleted))
    init = _mask(index[f] for f in task.init)
    partners = [init if init >> i & 1 else 0 for i in range(len(facts))]
    reached = init
    changed = True
    while changed:
        changed = False
        # The last round, which changes nothing, sees which actions the fixpoint allows.
        applicable = []
        for k, (pre_mask, pre, add, add_mask, del_mask) in enumerate(ops):
            if reached & pre_mask != pre_mask:
                continue
            alongside = reached
            for r in pre:
                alongside &= partners[r]
            if alongside & pre_mask != pre_mask:
                continue
            applicable.append(k)
            together = (alongside & ~del_mask) | add_mask
            for p in add:
                new = together & ~partners[p]
                if not new:
                    continue
                changed = True
                partners[p] |= new
                reached |= 1 << p
                while new:
                    low = new & -new
                    partners[low.bit_length() - 1] |= 1 << p
                    new ^= low
    return PairReach(facts, index, tuple(partners), tuple(applicable))
