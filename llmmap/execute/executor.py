"""The ground truth: run a parallel plan step by step, every hand at once, from the true state.

The rules, each checked at every step:
1. every action names a skill of the domain with arguments of the right types;
2. the hands an action claims are the hands it really occupies;
3. a hand does at most one action per step, and a joint skill occupies the two hands it names;
4. every precondition holds at the start of the step;
5. two actions of one step do not interfere: neither deletes what the other needs or adds;
6. after the last step the true goal holds;
7. `arms-cross` (under the `safe` rule, llmmap.plan.parallel): two hands working in one step
   keep their working positions apart along y, in mount order, by the clearance;
8. `joint-reach`: a joint skill's hands both reach the area it works in (checked before the
   other preconditions, so that it is named as what it is).
The plan's `order` edges must also point forward in time.
"""

from __future__ import annotations

from collections.abc import Sequence

from llmmap.errors import PddlError
from llmmap.pddl.grounding import GroundAction, apply_step, instantiate
from llmmap.pddl.model import Atom, Domain, Problem
from llmmap.plan.model import ParallelPlan
from llmmap.plan.parallel import FREE, ParallelRule
from llmmap.scene.model import Frozen

REACH = "arm_access"  # the domain's fact that a hand reaches an area


class Failure(Frozen):
    """Where and why a plan failed: step (0-based), hand, action, rule and unmet conditions."""

    rule: str
    step: int | None = None
    hand: str | None = None
    action: str | None = None
    reason: str
    unmet: tuple[str, ...] = ()

    def __str__(self) -> str:
        where = [] if self.step is None else [f"step {self.step + 1}"]
        if self.hand:
            where.append(f"{self.hand} {'hands' if ' and ' in self.hand else 'hand'}")
        if self.action:
            where.append(self.action)
        head = ", ".join(where)
        return f"{head}: {self.reason}" if head else self.reason


class ExecutionReport(Frozen):
    success: bool
    steps_executed: int
    actions_executed: int
    failure: Failure | None = None
    final_state: tuple[str, ...] = ()


def _fail(executed: int, count: int, state: frozenset[Atom], **failure) -> ExecutionReport:
    return ExecutionReport(
        success=False,
        steps_executed=executed,
        actions_executed=count,
        failure=Failure(**failure),
        final_state=tuple(str(a) for a in sorted(state)),
    )


def execute(
    domain: Domain,
    objects: dict[str, str],
    init: frozenset[Atom],
    goal: Sequence[Atom],
    plan: ParallelPlan,
    rule: ParallelRule = FREE,
) -> ExecutionReport:
    """Execute the plan against the true initial state and check the true goal; `rule` says
    whether the arms must also stay apart."""
    state = init
    count = 0
    numbered = list(plan.numbered())
    step_of = {n: t for n, t, _ in numbered}
    for i, j in plan.order:
        if i not in step_of or j not in step_of:
            return _fail(0, 0, state, rule="order", reason=f"order edge ({i}, {j}) names no action")
        if step_of[i] >= step_of[j]:
            return _fail(
                0,
                0,
                state,
                rule="order",
                step=step_of[j],
                reason=f"order edge ({i}, {j}) runs backwards in time",
            )
    for t, step in enumerate(plan.steps):
        ground: list[GroundAction] = []
        busy: dict[str, str] = {}
        for act in step:
            label = str(act)
            schema = domain.actions.get(act.action)
            if schema is None:
                return _fail(
                    t,
                    count,
                    state,
                    rule="skill",
                    step=t,
                    action=label,
                    reason=f"unknown skill {act.action!r}",
                )
            try:
                g = instantiate(domain, objects, schema, tuple(act.args))
            except PddlError as e:
                return _fail(t, count, state, rule="skill", step=t, action=label, reason=str(e))
            if sorted(act.hands) != sorted(g.hands):
                return _fail(
                    t,
                    count,
                    state,
                    rule="hands",
                    step=t,
                    action=label,
                    reason=f"claims hands {list(act.hands)} but occupies {list(g.hands)}",
                )
            for hand in g.hands:
                if hand in busy:
                    return _fail(
                        t,
                        count,
                        state,
                        rule="one-action-per-hand",
                        step=t,
                        hand=hand,
                        action=label,
                        reason=f"the {hand} hand is already doing {busy[hand]}",
                    )
                busy[hand] = label
            ground.append(g)
        for i, g in enumerate(ground):
            unreached = joint_reach_failure(g, state)
            if unreached is not None:
                return _fail(
                    t,
                    count,
                    state,
                    rule="joint-reach",
                    step=t,
                    hand=_hand(g),
                    action=str(g),
                    reason=unreached,
                    unmet=tuple(str(a) for a in sorted(g.pre - state) if a.predicate == REACH),
                )
            unmet = sorted(g.pre - state)
            if unmet:
                return _fail(
                    t,
                    count,
                    state,
                    rule="precondition",
                    step=t,
                    hand=_hand(g),
                    action=str(g),
                    reason="precondition not met: " + " ".join(map(str, unmet)),
                    unmet=tuple(map(str, unmet)),
                )
            for other in ground[:i]:
                clash = sorted(
                    (g.delete & (other.pre | other.add)) | (other.delete & (g.pre | g.add))
                )
                if clash:
                    return _fail(
                        t,
                        count,
                        state,
                        rule="interference",
                        step=t,
                        hand=_hand(g),
                        action=str(g),
                        reason=f"interferes with {other} in the same step over "
                        + " ".join(map(str, clash)),
                    )
        crossing = rule.crossing(ground, state)
        if crossing is not None:
            return _fail(
                t,
                count,
                state,
                rule="arms-cross",
                step=t,
                hand=crossing.upper.hand,
                action=crossing.upper.action,
                reason=str(crossing),
            )
        state = apply_step(state, ground)
        count += len(ground)
    unmet_goal = sorted(set(goal) - state)
    if unmet_goal:
        return _fail(
            len(plan.steps),
            count,
            state,
            rule="goal",
            reason="the true goal does not hold at the end: " + " ".join(map(str, unmet_goal)),
            unmet=tuple(map(str, unmet_goal)),
        )
    return ExecutionReport(
        success=True,
        steps_executed=len(plan.steps),
        actions_executed=count,
        final_state=tuple(str(a) for a in sorted(state)),
    )


def execute_problem(
    domain: Domain, problem: Problem, plan: ParallelPlan, rule: ParallelRule = FREE
) -> ExecutionReport:
    """Execute the plan from a PDDL problem's initial state and check the problem's goal."""
    return execute(domain, problem.all_objects(domain), problem.init, problem.goal, plan, rule)


def joint_reach_failure(action: GroundAction, state: frozenset[Atom]) -> str | None:
    """Why a joint skill's hands cannot both reach its area, or None (also for a skill of one
    hand, whose reach is an ordinary precondition)."""
    if len(action.hands) < 2:
        return None
    short = sorted(a for a in action.pre - state if a.predicate == REACH)
    if not short:
        return None
    areas = sorted({a.args[1] for a in short})
    reaches = {
        h: sorted(f.args[1] for f in state if f.predicate == REACH and f.args[0] == h)
        for h in action.hands
    }
    cannot = sorted({a.args[0] for a in short})
    said = "; ".join(f"{h} reaches {', '.join(reaches[h]) or 'no area'}" for h in cannot)
    return (
        f"the {' and '.join(action.hands)} hands cannot both reach {', '.join(areas)}: {said}"
    )


def _hand(action: GroundAction) -> str | None:
    """The hand an action's failure is about: its one hand, or a joint skill's two."""
    return " and ".join(action.hands) or None
