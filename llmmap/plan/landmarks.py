"""A lower bound on the steps of any plan: the actions some hand must do, one per step.

Landmarks from last achievers, filtered by h^2 mutexes.  A fact f that must hold at some
moment together with the facts C (the goal at the end; an action's shared preconditions just
before it) is either true since the start, or made true by a last achiever a, after which it
stays true.  Every fact c of C then holds before a and survives it, or is added by a, or is
made true later by an action that keeps f.  Achievers that fit none of these are never the
last, so the rest form an action landmark: one of them is in every plan.  The preconditions
they share must hold together just before it, which gives the next facts to explain.

Landmarks whose actions all occupy one hand and that share no action need as many actions of
that hand, each in a step of its own.
"""

from __future__ import annotations

from collections import defaultdict
from functools import cache

from llmmap.pddl.grounding import GroundTask
from llmmap.pddl.model import Atom
from llmmap.plan.mutex import PairReach

MAX_ITEMS = 5000  # facts to explain; far more than the tasks seen need, it only bounds the cost


def landmarks(task: GroundTask, reach: PairReach) -> list[frozenset[int]]:
    """Return action landmarks as sets of indices into the task's actions."""
    actions = task.actions
    achievers: dict[Atom, list[int]] = defaultdict(list)
    for i, a in enumerate(actions):
        for f in a.add:
            achievers[f].append(i)
    pre_mask = [reach.mask(a.pre) for a in actions]

    def alongside(i: int, fact: Atom) -> bool:
        """Return whether action i may fire while the fact holds."""
        j = reach.index.get(fact)
        return j is not None and reach.partners[j] & pre_mask[i] == pre_mask[i]

    @cache
    def kept_while(c: Atom, f: Atom) -> bool:
        """Return whether c may be made true while f holds and stays."""
        return any(f not in actions[b].delete and alongside(b, f) for b in achievers[c])

    def may_be_last(i: int, f: Atom, context: frozenset[Atom]) -> bool:
        a = actions[i]
        return all(
            c in a.add or (c not in a.delete and alongside(i, c)) or kept_while(c, f)
            for c in context
            if c != f
        )

    def true_throughout(f: Atom, context: frozenset[Atom]) -> bool:
        """Return whether f may hold from the start until the context holds."""
        return f in task.init and all(c in task.init or kept_while(c, f) for c in context)

    found: dict[frozenset[int], None] = {}
    todo = [(g, task.goal) for g in task.goal]
    seen: set[tuple[Atom, frozenset[Atom]]] = set()
    while todo and len(seen) < MAX_ITEMS:
        f, context = todo.pop()
        if (f, context) in seen or true_throughout(f, context):
            continue
        seen.add((f, context))
        last = frozenset(i for i in achievers[f] if may_be_last(i, f, context))
        if not last:
            continue
        found[last] = None
        shared = frozenset.intersection(*(actions[i].pre for i in last))
        todo += [(p, shared) for p in shared]
    return list(found)


def _disjoint(sets: list[frozenset[int]]) -> int:
    """Return the size of a family of pairwise disjoint sets, chosen greedily, smallest first."""
    used: set[int] = set()
    count = 0
    for s in sorted(sets, key=len):
        if not s & used:
            used |= s
            count += 1
    return count


def busiest_hand(task: GroundTask, found: list[frozenset[int]]) -> int:
    """Return a lower bound on the makespan: the most actions one hand must do."""

    def only(hand: str) -> list[frozenset[int]]:
        return [s for s in found if all(hand in task.actions[i].hands for i in s)]

    return max((_disjoint(only(h)) for h in task.hands), default=0)


def fewest_actions(found: list[frozenset[int]]) -> int:
    """Return a lower bound on the number of actions of any plan."""
    return _disjoint(found)
