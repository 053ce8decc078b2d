"""From actions in sequence to a partial order, and from a partial order to parallel steps."""

from __future__ import annotations

from collections.abc import Iterable, Sequence

from llmmap.pddl.grounding import GroundAction, apply_step
from llmmap.pddl.model import Atom
from llmmap.plan.model import ParallelPlan, PlanAction, PlanStats
from llmmap.plan.parallel import FREE, ParallelRule


def interfere(a: GroundAction, b: GroundAction) -> bool:
    """Return whether two actions may not share a step: same hand, or one deletes what the other
    needs or adds."""
    if set(a.hands) & set(b.hands):
        return True
    return bool(a.delete & (b.pre | b.add) or b.delete & (a.pre | a.add))


def first_fault(
    init: frozenset[Atom],
    goal: Iterable[Atom],
    steps: Sequence[Sequence[GroundAction]],
    rule: ParallelRule = FREE,
) -> str | None:
    """Return why the steps are no plan from init to the goal, or None when they are one.

    A planner's own check of what an outside solver returned, under the executor's rules
    (the executor stays the judge, with its full report)."""
    state = init
    for t, step in enumerate(steps):
        for i, a in enumerate(step):
            if not a.pre <= state:
                return f"step {t}: {a} needs " + " ".join(map(str, sorted(a.pre - state)))
            clash = next((b for b in step[:i] if interfere(a, b)), None)
            if clash is not None:
                return f"step {t}: {a} interferes with {clash}"
        crossing = rule.crossing(step, state)
        if crossing is not None:
            return f"step {t}: {crossing}"
        state = apply_step(state, step)
    unmet = sorted(set(goal) - state)
    return "the goal does not hold: " + " ".join(map(str, unmet)) if unmet else None


def must_precede(first: GroundAction, then: GroundAction) -> bool:
    """Return whether `then`, coming after `first` in a valid sequence, must stay after it."""
    return interfere(first, then) or bool(first.add & then.pre)


def deorder(actions: Sequence[GroundAction]) -> set[tuple[int, int]]:
    """Return the ordering edges a valid sequential plan keeps: every pair that interferes or
    where the earlier one produces what the later one needs, the hand's own chain included.

    Any linearisation of these edges, and any layering of them into steps, reaches the same
    state, because only non-interfering actions are left unordered."""
    return {
        (i, j)
        for j in range(len(actions))
        for i in range(j)
        if must_precede(actions[i], actions[j])
    }


def transitive_reduction(n: int, edges: set[tuple[int, int]]) -> set[tuple[int, int]]:
    """Drop every edge implied by a longer path (edges go from lower to higher numbers)."""
    succ: dict[int, set[int]] = {i: set() for i in range(n)}
    for i, j in edges:
        succ[i].add(j)
    reach: dict[int, set[int]] = {}
    for i in reversed(range(n)):
        reach[i] = set()
        for j in succ[i]:
            reach[i] |= {j} | reach[j]
    return {(i, j) for i, j in edges if not any(j in reach[k] for k in succ[i] if k != j)}


def earliest_steps(n: int, edges: set[tuple[int, int]]) -> list[int]:
    """Return each action's earliest step: one after the latest of its predecessors.

    Edges run from lower to higher numbers, so by the time an edge into j is read every edge
    into its source has been read already."""
    step = [0] * n
    for i, j in sorted(edges, key=lambda e: e[1]):
        step[j] = max(step[j], step[i] + 1)
    return step


def to_plan_action(action: GroundAction) -> PlanAction:
    return PlanAction(action=action.name, args=action.args, hands=action.hands)


def plan_from_steps(steps: Sequence[Sequence[GroundAction]], stats: PlanStats) -> ParallelPlan:
    """Build the plan of given steps, ordering only actions of different steps that depend."""
    flat = [(t, a) for t, step in enumerate(steps) for a in step]
    edges = {
        (i, j)
        for j, (tj, aj) in enumerate(flat)
        for i, (ti, ai) in enumerate(flat[:j])
        if ti < tj and must_precede(ai, aj)
    }
    return ParallelPlan(
        makespan=len(steps),
        steps=tuple(tuple(to_plan_action(a) for a in step) for step in steps),
        order=tuple(sorted(transitive_reduction(len(flat), edges))),
        stats=stats,
    )


def plan_from_sequence(
    actions: Sequence[GroundAction],
    stats: PlanStats,
    rule: ParallelRule = FREE,
    init: frozenset[Atom] = frozenset(),
) -> ParallelPlan:
    """Deorder a sequential plan and schedule every action at its earliest step; under a safe
    rule, actions whose arms would cross are scheduled apart (`init` is the state the
    sequence starts from: where things are decides where the hands work)."""
    edges = deorder(actions)
    if rule.safe:
        return plan_from_steps(steps_apart(actions, edges, rule, init), stats)
    step_of = earliest_steps(len(actions), edges)
    makespan = max(step_of, default=-1) + 1
    steps: list[list[GroundAction]] = [[] for _ in range(makespan)]
    for a, t in zip(actions, step_of, strict=True):
        steps[t].append(a)
    return plan_from_steps(steps, stats)


def steps_apart(
    actions: Sequence[GroundAction],
    edges: set[tuple[int, int]],
    rule: ParallelRule,
    init: frozenset[Atom],
) -> list[list[GroundAction]]:
    """List scheduling: step after step, take every action whose predecessors are done, the
    longest chain still behind it first, unless its arms would cross one already taken.

    What is done is always closed under the edges, so its actions in steps reach the state a
    linearisation would, and the crossing is judged in that state, as the executor does.
    Without crossings it is the earliest-step schedule."""
    n = len(actions)
    before: list[set[int]] = [set() for _ in range(n)]
    after: list[list[int]] = [[] for _ in range(n)]
    for i, j in edges:
        before[j].add(i)
        after[i].append(j)
    chain = [0] * n  # the longest chain of successors
    for i in reversed(range(n)):
        chain[i] = max((chain[j] + 1 for j in after[i]), default=0)
    done: set[int] = set()
    state = init
    steps: list[list[GroundAction]] = []
    while len(done) < n:
        ready = sorted(
            (j for j in range(n) if j not in done and before[j] <= done),
            key=lambda j: (-chain[j], j),
        )
        # The first ready action always goes: one action alone never crosses.
        taken: list[int] = ready[:1]
        for j in ready[1:]:
            if rule.crossing([*(actions[i] for i in taken), actions[j]], state) is None:
                taken.append(j)
        step = [actions[i] for i in sorted(taken)]
        steps.append(step)
        done.update(taken)
        state = apply_step(state, step)
    return steps


def sequential_plan(actions: Sequence[GroundAction], stats: PlanStats) -> ParallelPlan:
    """Keep a sequential plan as it is: one action per step (the LLM+P ablation)."""
    return plan_from_steps([[a] for a in actions], stats)
