"""Greedy action elimination: drop the actions a valid plan does not need.

An action goes when the plan still reaches the goal without it and without every later action
that then no longer applies (Nakhost and Müller's greedy action elimination, ICAPS 2010), step
by step under the parallel rule.  Dropping actions from a step never makes two of the rest
interfere, but under `safe` the arms rule reads where things are, which an earlier drop may
change, so every step is judged again.  It costs a few milliseconds and never adds a step or
an action: a plan whose fewest actions were not proven often loses some (StackBlock-10 in two
piles, seeds 0-4: 42.6 -> 39.8 actions on average, the same makespans).
"""

from __future__ import annotations

import time
from collections.abc import Sequence
from itertools import groupby
from operator import itemgetter

from llmmap.pddl.grounding import GroundAction, apply_step
from llmmap.pddl.model import Atom
from llmmap.plan.parallel import ParallelRule

_Timed = list[tuple[int, GroundAction]]  # (step, action), in step order


def drop_redundant_actions(
    init: frozenset[Atom],
    goal: frozenset[Atom],
    steps: Sequence[Sequence[GroundAction]],
    rule: ParallelRule,
    deadline: float = float("inf"),
) -> list[list[GroundAction]]:
    """Return the steps of a valid plan without the actions it does not need, the empty steps
    left out; passes over the plan until one drops nothing, or the deadline (monotonic clock)
    passes, since each pass's result is a valid plan."""
    timed: _Timed = [(t, a) for t, step in enumerate(steps) for a in step]
    dropped = True
    while dropped and time.monotonic() < deadline:
        dropped = False
        k = 0
        while k < len(timed) and time.monotonic() < deadline:
            shorter = _without(init, goal, timed, k, rule)
            if shorter is None:
                k += 1
            else:  # the action after the dropped one is now the k-th
                timed, dropped = shorter, True
    return [[a for _, a in group] for _, group in groupby(timed, key=itemgetter(0))]


def _without(
    init: frozenset[Atom], goal: frozenset[Atom], timed: _Timed, drop: int, rule: ParallelRule
) -> _Timed | None:
    """The plan without its `drop`-th action and every later one that then no longer applies,
    or None when that is no plan."""
    kept: _Timed = []
    state = init
    rest = (x for k, x in enumerate(timed) if k != drop)
    for t, group in groupby(rest, key=itemgetter(0)):
        step = [a for _, a in group if a.pre <= state]
        if rule.crossing(step, state) is not None:
            return None
        kept += [(t, a) for a in step]
        state = apply_step(state, step)
    return kept if goal <= state else None
