"""Greedy action elimination: drop the actions a valid plan does not need.

An action goes when the plan still reaches the goal without it and without every later action
that then no longer applies (Nakhost and Müller's greedy action elimination, ICAPS 2010), step
by step under the parallel rule.  Dropping actions from a step never makes two of the rest
interfere, but under `safe` the arms rule reads where things are, which an earlier drop may
change, so every step after a drop is judged again, until the state is again the one the plan
had there: from then on the plan is as before, and valid.  It costs milliseconds and never adds
a step or an action: a plan whose fewest actions were not proven often loses some
(StackBlock-10 in two piles, seeds 0-4: 42.6 -> 39.8 actions on average, the same makespans).
"""

from __future__ import annotations

import time
from collections.abc import Sequence

from llmmap.pddl.grounding import GroundAction, apply_step
from llmmap.pddl.model import Atom
from llmmap.plan.parallel import ParallelRule

# At most this many actions are looked at in all, counted rather than timed so that the plan
# is the same on a slow machine as on a fast one; a 62-action plan took 3300.
MAX_WORK = 300_000

_Steps = list[list[GroundAction]]


def drop_redundant_actions(
    init: frozenset[Atom],
    goal: frozenset[Atom],
    steps: Sequence[Sequence[GroundAction]],
    rule: ParallelRule,
    deadline: float = float("inf"),
    max_work: int = MAX_WORK,
) -> _Steps:
    """Return the steps of a valid plan without the actions it does not need, the empty steps
    left out.  Passes over the plan until one drops nothing, `max_work` actions have been
    looked at, or the deadline (monotonic clock) passes: each pass's plan is valid."""
    plan: _Steps = [list(step) for step in steps]
    work = 0
    dropped = True
    while dropped and work < max_work and time.monotonic() < deadline:
        dropped = False
        states = _states(init, plan)
        t, i = 0, 0
        while t < len(plan) and work < max_work and time.monotonic() < deadline:
            if i >= len(plan[t]):
                t, i = t + 1, 0
                continue
            shorter, looked_at = _without(plan, states, t, i, goal, rule)
            work += looked_at
            if shorter is None:
                i += 1
            else:  # the action after the dropped one is now the i-th of step t
                plan, dropped = shorter, True
                states = _states(init, plan)
    return [step for step in plan if step]


def _states(init: frozenset[Atom], plan: _Steps) -> list[frozenset[Atom]]:
    """The state before each step, and after the last."""
    states = [init]
    for step in plan:
        states.append(apply_step(states[-1], step))
    return states


def _without(
    plan: _Steps,
    states: list[frozenset[Atom]],
    t: int,
    i: int,
    goal: frozenset[Atom],
    rule: ParallelRule,
) -> tuple[_Steps | None, int]:
    """The plan without action i of step t and every later one that then no longer applies, or
    None when that is no plan; and how many actions were looked at."""
    out = plan[:t]
    state = states[t]
    looked_at = 0
    for u in range(t, len(plan)):
        step = plan[u][:i] + plan[u][i + 1 :] if u == t else plan[u]
        looked_at += len(step)
        kept = [a for a in step if a.pre <= state]
        if rule.crossing(kept, state) is not None:
            return None, looked_at
        state = apply_step(state, kept)
        out.append(kept)
        if state == states[u + 1]:  # back on the plan's own path, which reaches the goal
            return out + plan[u + 1 :], looked_at
    return (out if goal <= state else None), looked_at
