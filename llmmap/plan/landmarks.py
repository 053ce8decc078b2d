"""A lower bound on the steps of any plan: the actions some hand must do, one per step.

Landmarks from last achievers, filtered by h^2 mutexes.  A fact f that must hold at some
moment together with the facts C (the goal at the end; an action's shared preconditions just
before it) is either true since the start, or made true by a last achiever a, after which it
stays true.  Every fact c of C then holds before a and survives it, or is added by a, or is
made true later by an action that keeps f.  Achievers that fit none of these are never the
last, so the rest form an action landmark: one of them is in every plan.  The preconditions
they share must hold together just before it, which gives the next facts to explain.

The facts of a context are first completed with what they imply.  An exactly-one fact group
(e.g. where a block is) takes one value, so its member is implied when it is the only one
alongside the context, or when some fact f of the context freezes the group: every action
that would change it deletes f or needs a fact that never holds with f.  Then the group
keeps, up to the moment of the context, the value it had right after f's last achiever, so
it is one of those the possible last achievers leave.  A block resting on another at the
end stays where it was placed, so the placing hand is the one that reaches where the pile
stands; the pairs of h^2 alone miss that three-fact reason.

When the possible last achievers share no fact of some predicate but each needs one (the
block lifted by one hand or by another), one of those facts must be made true first, unless
one holds at the start: their achievers form a landmark too.

Landmarks that share no action and whose actions all occupy some hand of a team need as many
actions of the team, and each hand does one per step: a bound on the steps.
"""

from __future__ import annotations

from collections import defaultdict
from collections.abc import Sequence
from functools import cache
from itertools import combinations

from llmmap.pddl.grounding import GroundTask
from llmmap.pddl.model import Atom
from llmmap.plan.invariants import FactGroup
from llmmap.plan.mutex import PairReach

MAX_TEAM_HANDS = 6  # up to this many hands, every team of them gets a bound
MAX_ITEMS = 5000  # facts to explain; far more than the tasks seen need, it only bounds the cost


def landmarks(
    task: GroundTask, reach: PairReach, groups: Sequence[FactGroup] = ()
) -> list[frozenset[int]]:
    """Return action landmarks as sets of indices into the task's actions."""
    actions = task.actions
    achievers: dict[Atom, list[int]] = defaultdict(list)
    for i, a in enumerate(actions):
        for f in a.add:
            achievers[f].append(i)
    # Exactly-one groups of reached facts, and the actions that may change each.
    values = [
        frozenset(x for x in g.facts if reach.reached(x))
        for g in groups
        if g.exactly_one and len(g.facts) > 1
    ]
    changers = [sorted({i for x in v for i in achievers[x]}) for v in values]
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

    def last_achievers(f: Atom, context: frozenset[Atom]) -> frozenset[int]:
        return frozenset(i for i in achievers[f] if may_be_last(i, f, context))

    @cache
    def freezes(f: Atom, g: int) -> bool:
        """Return whether no action may change group g while f holds and stays."""
        return all(f in actions[b].delete or not alongside(b, f) for b in changers[g])

    def left_by(i: int, g: int) -> frozenset[Atom]:
        """Return the values of group g that may hold right after action i."""
        a = actions[i]
        return (values[g] & a.add) or frozenset(
            x for x in values[g] if x not in a.delete and alongside(i, x)
        )

    @cache
    def completed(context: frozenset[Atom]) -> frozenset[Atom]:
        """Return the context with the group values it implies."""
        known = set(context)
        grew = True
        while grew:
            grew = False
            along = reach.alongside(known)
            open_groups = [g for g, v in enumerate(values) if not v & known]
            for g in open_groups:
                possible = {x for x in values[g] if along >> reach.index[x] & 1}
                now = frozenset(known)
                for f in sorted(now):
                    if not possible:
                        break
                    if f in values[g] or not freezes(f, g):
                        continue
                    left: set[Atom] = set()
                    for i in last_achievers(f, now):
                        left |= left_by(i, g)
                    if true_throughout(f, now):
                        left |= values[g] & task.init
                    possible &= left
                if len(possible) == 1:
                    known |= possible
                    grew = True
        return frozenset(known)

    found: dict[frozenset[int], None] = {}
    todo = [(g, completed(task.goal)) for g in task.goal]
    seen: set[tuple[Atom, frozenset[Atom]]] = set()
    while todo and len(seen) < MAX_ITEMS:
        f, context = todo.pop()
        if (f, context) in seen or true_throughout(f, context):
            continue
        seen.add((f, context))
        last = last_achievers(f, context)
        if not last:
            continue
        found[last] = None
        shared = frozenset.intersection(*(actions[i].pre for i in last))
        for options in _alternatives([actions[i].pre - shared for i in last]):
            if not options & task.init:
                made = frozenset(i for x in options for i in achievers[x])
                if made:
                    found[made] = None
        shared = completed(shared)
        todo += [(p, shared) for p in shared]
    return list(found)


def _alternatives(needs: list[frozenset[Atom]]) -> list[frozenset[Atom]]:
    """Return, per predicate that each of the sets has, the facts of it they hold together:
    one of those holds before whichever action of a landmark fires (e.g. the block lifted by
    one hand or by the other before it is placed)."""
    by_predicate: list[dict[str, set[Atom]]] = []
    for need in needs:
        mine: dict[str, set[Atom]] = defaultdict(set)
        for f in need:
            mine[f.predicate].add(f)
        by_predicate.append(mine)
    common = set.intersection(*(set(m) for m in by_predicate))
    return [frozenset().union(*(m[p] for m in by_predicate)) for p in sorted(common)]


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
    """Return a lower bound on the makespan: the most steps some team of hands needs for the
    landmarks only its hands can do.  Each action of such a landmark occupies a hand of the
    team, and a hand does one action per step, so k disjoint ones take k / |team| steps; a
    team of one is the busiest hand.  Two hands that alone reach where a pile stands share
    its placements."""
    hands = [frozenset(a.hands) for a in task.actions]

    def steps(team: frozenset[str]) -> int:
        mine = [s for s in found if all(hands[i] & team for i in s)]
        return -(-_disjoint(mine) // len(team))

    return max((steps(team) for team in _teams(task.hands)), default=0)


def _teams(hands: Sequence[str]) -> list[frozenset[str]]:
    """Return the teams of hands to bound: every one, up to MAX_TEAM_HANDS hands in the cell;
    beyond, single hands and pairs."""
    largest = len(hands) if len(hands) <= MAX_TEAM_HANDS else 2
    return [
        frozenset(team) for size in range(1, largest + 1) for team in combinations(hands, size)
    ]


def fewest_actions(found: list[frozenset[int]]) -> int:
    """Return a lower bound on the number of actions of any plan."""
    return _disjoint(found)
