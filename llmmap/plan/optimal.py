"""Makespan-optimal planning: a step encoding solved by clingo, one more step per horizon.

The grounded task is pruned with fact groups (llmmap.plan.invariants) and h^2 mutexes
(llmmap.plan.mutex); its actions are merged into classes (ActionClass) and become facts for
`steps.lp`.  The horizon starts at a lower bound (the relaxed depth of the goal, or the
actions one hand must do: llmmap.plan.landmarks) and grows by one step at a time in one
multi-shot clingo control, the goal switched on only at the horizon asked for, so the first
satisfiable horizon is the minimal number of parallel steps.  At that horizon a second call
minimises the number of actions, or the total cost first when the problem asks for least cost
(`:action-costs`).  With one action per step the same search gives the fewest actions (the
LLM+P ablation).  Under the `safe` step rule (llmmap.plan.parallel) `arms.lp` adds the
arms-cross constraint, so the makespan found is the minimal one under that rule.
"""

from __future__ import annotations

import threading
import time
from collections import defaultdict
from collections.abc import Iterable, Iterator, Mapping, Sequence
from dataclasses import dataclass, fields
from enum import Enum
from importlib.resources import files
from itertools import combinations

import clingo

from llmmap.errors import PlannerCrashed, PlannerTimeout, Unsolvable
from llmmap.pddl.costs import action_costs
from llmmap.pddl.grounding import GroundAction, GroundTask, apply_step, ground
from llmmap.pddl.model import Atom, Domain, Problem
from llmmap.plan.arms import ARMS_PROGRAM, arm_facts
from llmmap.plan.deadline import run_with_deadline
from llmmap.plan.elimination import drop_redundant_actions
from llmmap.plan.invariants import FactGroup, prune
from llmmap.plan.landmarks import busiest_hand, fewest_actions, landmarks
from llmmap.plan.model import ParallelPlan, PlanStats
from llmmap.plan.mutex import PairReach, pair_reach
from llmmap.plan.parallel import FREE, ParallelRule
from llmmap.plan.partial_order import plan_from_steps
from llmmap.plan.relaxed import relaxed_layers

Steps = list[list[GroundAction]]

# While no plan is known, a horizon gets as many conflicts as the search met before it, and
# at least PROBE_MIN_CONFLICTS, before a longer one is probed for any plan; counted in
# conflicts, so that the search, and the plan, are the same on a slow machine as on a fast
# one.  A slice also ends once half the time left has passed, so that under a tight limit a
# probe still gets its turn.
PROBE_MIN_CONFLICTS = 10_000
# Steps grounded in the first call beyond the relaxed layer where every fact is reached.
FIRST_STEPS_AHEAD = 8
# The search itself stops this share of the time limit (at most HARD_MARGIN_S) before the
# hard deadline at which its process is killed, so that it can still return its best plan.
SOFT_SHARE = 0.1
HARD_MARGIN_S = 1.0
# Minimising actions gets this share of the conflicts the makespan search met, and at least
# FEWEST_MIN_CONFLICTS for a program of up to FEWEST_REFERENCE_RULES ground rules, fewer for a
# larger one in proportion (a conflict's propagation costs about in proportion to the
# program).  The proving search gets FEWEST_PROOF_SHARE of that least budget, whatever the
# makespan search met, and branch-and-bound the rest.  Counted in conflicts, not seconds, so
# that the plan returned is the same on a busy machine as on an idle one.  The 80 paper
# instances prove their fewest actions within 4700 conflicts (StackBlock-5 seed 16, safe,
# about 60 000 rules at its 12 steps).
FEWEST_SHARE = 0.5
FEWEST_MIN_CONFLICTS = 8_000
FEWEST_REFERENCE_RULES = 60_000
FEWEST_PROOF_SHARE = 0.75
# Once the solve calls have met this many conflicts, clasp also simplifies the clauses before
# each call (SatELite-like preprocessing, as clasp's `trendy` configuration does).  A search
# that long is in its hard horizons, where that pays; below, the preprocessing costs more
# than the search (StackBlock-5 seeds 0-19: 8-12 % slower with it from the start).
HARD_SEARCH_CONFLICTS = 10_000
HARD_SEARCH_SAT_PREPRO = "2,iter=20,occ=25,time=240,size=4000"

# What a search in a child process leaves for the process's exit to free: freeing clingo's
# control and the grounded task took about 0.015 s of a 0.35 s StackBlock-5 plan, spent
# before the answer went back.
_LEFT_FOR_EXIT: list[object] = []


class Outcome(Enum):
    SAT = "sat"
    UNSAT = "unsat"
    UNKNOWN = "unknown"


@dataclass(frozen=True)
class Analysis:
    """The task ready to encode: pruned actions, invariants, the relaxed depths."""

    task: GroundTask
    groups: tuple[FactGroup, ...]
    reach: PairReach
    mutexes: tuple[tuple[Atom, Atom], ...]
    depth: int  # the relaxed layer that reaches the goal
    saturation: int  # the relaxed layer by which every fact is reached
    costs: tuple[int, ...] | None  # per action of `task`, when cost is to be minimised


@dataclass(frozen=True)
class Prepared(Analysis):
    """The task ready to encode, with bounds on the horizon."""

    lower_bound: int  # on the makespan
    fewest_actions: int  # a lower bound on the actions, so on the steps of a sequential plan
    cap: int
    cap_proven: bool  # whether no plan can be longer than the cap (a count of states)


def prepare(domain: Domain, problem: Problem, max_horizon: int | None = None) -> Prepared:
    """Ground, prune with invariants and mutexes, and bound the horizon; raise Unsolvable when
    that proves no plan exists."""
    return bound_horizon(analyse(domain, problem), max_horizon)


def analyse(domain: Domain, problem: Problem) -> Analysis:
    """Ground and prune with invariants and mutexes; raise Unsolvable when that proves no
    plan exists."""
    task, groups = prune(domain, ground(domain, problem))
    reach = pair_reach(task)
    if not reach.consistent(task.goal):
        unmet = sorted(g for g in task.goal if not reach.reached(g))
        if unmet:
            raise Unsolvable("the goal is unreachable: " + " ".join(map(str, unmet)))
        raise Unsolvable(
            "the goal asks for facts that never hold together: "
            + " ".join(f"{p} and {q}" for p, q in reach.mutex_pairs(task.goal))
        )
    # An action that changes nothing never helps; one whose precondition is mutex never fires.
    kept = tuple(
        a for a in map(task.actions.__getitem__, reach.applicable) if a.delete or not a.add <= a.pre
    )
    task = GroundTask(kept, task.init, task.goal, task.hands)
    layers = relaxed_layers(task.actions, task.init)
    depth = layers.depth(task.goal)
    assert depth is not None, "h^2 reaches the goal, so the delete relaxation does"
    return Analysis(
        task,
        groups,
        reach,
        _mutexes(task.fluents, groups, reach),
        depth,
        max(layers.fact_layer.values(), default=0),
        action_costs(domain, problem, task.actions),
    )


def bound_horizon(analysis: Analysis, max_horizon: int | None = None) -> Prepared:
    """Add the bounds on the horizon: from landmarks below, from a count of states above."""
    task, groups = analysis.task, analysis.groups
    found = landmarks(task, analysis.reach, groups)
    bound = max(analysis.depth, busiest_hand(task, found))
    actions = max(bound, fewest_actions(found))
    states = _state_bound(task, groups)
    cap = max_horizon if max_horizon is not None else max(actions, len(task.fluents))
    proven = states - 1 <= cap
    return Prepared(
        **{f.name: getattr(analysis, f.name) for f in fields(Analysis)},
        lower_bound=bound,
        fewest_actions=actions,
        cap=max(actions, states - 1) if proven else cap,
        cap_proven=proven,
    )


def _mutexes(
    fluents: set[Atom], groups: Sequence[FactGroup], reach: PairReach
) -> tuple[tuple[Atom, Atom], ...]:
    """Return the pairs of fluents the encoding keeps apart: those of each fact group, and the
    pairs h^2 finds where a fact is in no group.  h^2's other pairs, across groups, cost more
    grounding than their propagation saves: about 30 % of the CPU time on StackBlock-8 with
    four hands (the dual-nicol cell), and within the noise on StackBlock-5 with two."""
    pairs: set[tuple[Atom, Atom]] = set()
    grouped: set[Atom] = set()
    for g in groups:
        mine = g.facts & fluents
        pairs |= set(combinations(sorted(mine, reverse=True), 2))
        grouped |= mine
    loose = fluents - grouped
    pairs |= {(p, q) for p, q in reach.mutex_pairs(fluents) if p in loose or q in loose}
    return tuple(sorted(pairs))


def _state_bound(task: GroundTask, groups: Sequence[FactGroup]) -> int:
    """Return an upper bound on the reachable states: a shortest plan never repeats a state."""
    left = set(task.fluents)
    bound = 1
    for g in sorted(groups, key=lambda g: -len(g.facts)):
        mine = g.facts & left
        if mine:
            bound *= len(mine) + (0 if g.exactly_one and mine == g.facts else 1)
            left -= mine
    return bound * 2 ** len(left)


def _clashes(task: GroundTask, reach: PairReach) -> Iterator[tuple[Atom, list[int], list[int]]]:
    """Yield (fact, deleters, users) such that no deleter may share a step with a user.

    Deleters come grouped by the hands they occupy; users are the actions of other hands that
    need or add the fact and may fire alongside one of the deleters.  Actions that share a hand
    never meet, and neither do actions whose preconditions are mutex, so every other pair of
    the executor's interference rule is excluded anyway.  An action without a hand counts as a
    hand of its own."""
    hands = [a.hands or (f"#{i}",) for i, a in enumerate(task.actions)]
    # The hands each action occupies as bits, one of its own for an action without a hand.
    bit: dict[str, int] = {}
    for h in hands:
        for name in h:
            bit.setdefault(name, 1 << len(bit))
    busy = [sum(map(bit.__getitem__, h)) for h in hands]
    pre = [reach.mask(a.pre) for a in task.actions]
    beside = [reach.alongside(a.pre) for a in task.actions]
    deleters: dict[Atom, dict[tuple[str, ...], list[int]]] = defaultdict(lambda: defaultdict(list))
    for i, a in enumerate(task.actions):
        for f in a.delete:
            deleters[f][hands[i]].append(i)
    users: dict[Atom, list[int]] = defaultdict(list)
    for i, a in enumerate(task.actions):
        for f in a.pre | a.add:
            if f in deleters:
                users[f].append(i)
    for f, by_hands in deleters.items():
        for ds in by_hands.values():
            # One mask for the whole class: it may let through a user no deleter meets, which
            # only adds a redundant rule.
            alongside = 0
            for i in ds:
                alongside |= beside[i]
            mine = busy[ds[0]]
            meet = [u for u in users[f] if not busy[u] & mine and pre[u] & alongside == pre[u]]
            if meet:
                yield f, ds, meet


@dataclass(frozen=True)
class ActionClass:
    """Ground actions that differ only in facts of fact groups they require, e.g. the moves
    of one object to one point from wherever it is.  Choosing the class, not the action,
    keeps the encoding small.  At most one member applies in any state; a member deletes (or
    deletes and adds back) its own fact of each group it `clears`, and as that is the one
    fact of the group that holds, emptying the group does the same."""

    members: tuple[int, ...]  # action numbers
    pre: frozenset[Atom]  # what every member needs
    add: frozenset[Atom]
    delete: frozenset[Atom]  # what every member deletes besides the groups it clears
    clears: tuple[int, ...]
    varying: tuple[frozenset[Atom], ...]  # per member, what it needs besides `pre`


def action_classes(prepared: Analysis) -> tuple[ActionClass, ...]:
    """Merge the actions that may share a class; the rest are classes of one."""
    task = prepared.task
    fluents = task.fluents
    # Static facts hold throughout: they tell no action apart, even where a group has them.
    group_of: dict[Atom, int] = {}
    for g, group in enumerate(prepared.groups):
        for f in group.facts & fluents:
            group_of.setdefault(f, g)
    # Per action, its facts of fact groups: what may tell the members of a class apart.
    in_groups = frozenset(group_of)
    grouped = [a.pre & in_groups for a in task.actions]
    candidates: dict[tuple, list[int]] = defaultdict(list)
    for i, a in enumerate(task.actions):
        # Per group the role of the action's fact in it: consumed, or only tested.
        roles = tuple(sorted((group_of[f], f in a.delete or f in a.add) for f in grouped[i]))
        if len({g for g, _ in roles}) < len(roles):
            roles = (("alone", i),)  # two facts of one group: never merged
        key = (a.name, a.hands, (a.pre & fluents) - grouped[i], a.add, a.delete - grouped[i], roles)
        if prepared.costs is not None:  # a class has one cost, its weight when minimising
            key += (prepared.costs[i],)
        candidates[key].append(i)
    classes: list[ActionClass] = []
    for members in candidates.values():
        for part in _exclusive_parts(members, grouped, prepared.reach):
            classes.append(_action_class(task, part, grouped, group_of))
    return tuple(classes)


def _action_class(
    task: GroundTask, members: list[int], grouped: list[frozenset[Atom]], group_of: dict[Atom, int]
) -> ActionClass:
    if len(members) == 1:
        a = task.actions[members[0]]
        return ActionClass(tuple(members), a.pre, a.add, a.delete, (), (frozenset(),))
    common = frozenset.intersection(*(grouped[i] for i in members))
    varying = [grouped[i] - common for i in members]
    first = task.actions[members[0]]
    clears = sorted({group_of[f] for f in varying[0] if f in first.delete or f in first.add})
    return ActionClass(
        members=tuple(members),
        pre=(first.pre - grouped[members[0]]) | common,
        add=first.add,
        delete=first.delete - varying[0],
        clears=tuple(clears),
        varying=tuple(varying),
    )


def _exclusive_parts(
    members: list[int], grouped: list[frozenset[Atom]], reach: PairReach
) -> list[list[int]]:
    """Split the members so that no two of a part can apply in one state: otherwise both
    would be chosen at once, and a class stands for one action."""
    # Each member's facts are consistent (its action's precondition is), so two members may
    # apply together exactly when every fact of one may hold alongside all those of the other.
    mask = {i: reach.mask(grouped[i]) for i in members}
    along = {i: reach.alongside(grouped[i]) for i in members}
    parts: list[list[int]] = []
    for i in members:
        for part in parts:
            if all(along[i] & mask[j] != mask[j] for j in part):
                part.append(i)
                break
        else:
            parts.append([i])
    return parts


@dataclass(frozen=True)
class Encoding:
    """The facts for `steps.lp`, and the classes its `occ(K,T)` atoms number."""

    facts: str
    classes: tuple[ActionClass, ...]
    arms: bool = False  # whether the facts keep the arms apart, for `arms.lp`


def encode(prepared: Analysis, sequential: bool = False, rule: ParallelRule = FREE) -> Encoding:
    """Return the task as facts for `steps.lp`, with facts, classes and actions numbered; one
    action per step needs no interference facts, nor arms kept apart."""
    task = prepared.task
    fluents = sorted(task.fluents)
    num = {f: i for i, f in enumerate(fluents)}
    hands = {h: i for i, h in enumerate(task.hands)}
    classes = action_classes(prepared)
    class_of = {i: k for k, c in enumerate(classes) for i in c.members}
    clash_facts: list[str] = []
    watched: set[int] = set()  # members that clash on their own, so the encoding names them
    for c, (_, ds, us) in enumerate(() if sequential else _clashes(task, prepared.reach)):
        for name, actions in (("xdel", ds), ("xuse", us)):
            whole, lone = _clash_parts(actions, classes, class_of)
            clash_facts += [f"{name}({k},{c})." for k in whole]
            clash_facts += [f"{name}m({i},{c})." for i in lone]
            watched.update(lone)
    arms = arm_facts(task, classes, num, hands, FREE if sequential else rule)
    watched.update(arms.members)
    conjunctions: dict[frozenset[Atom], int] = {}
    alternatives: dict[frozenset[int], int] = {}
    out: list[str] = []
    for k, c in enumerate(classes):
        out.append(f"class({k}).")
        out += [f"uses({k},{hands[h]})." for h in task.actions[c.members[0]].hands]
        out += [f"pre({k},{i})." for i in _numbered(c.pre, num)]
        out += [f"add({k},{i})." for i in _numbered(c.add, num)]
        out += [f"del({k},{i})." for i in _numbered(c.delete, num)]
        out += [f"clears({k},{g})." for g in c.clears]
        if prepared.costs is not None:
            out.append(f"cost({k},{prepared.costs[c.members[0]]}).")
        if len(c.members) > 1:
            options = frozenset(conjunctions.setdefault(v, len(conjunctions)) for v in c.varying)
            out.append(f"alt({k},{alternatives.setdefault(options, len(alternatives))}).")
            for i, varying in zip(c.members, c.varying, strict=True):
                if i in watched:
                    out.append(f"mem({k},{i}).")
                    out += [f"mpre({i},{j})." for j in _numbered(varying, num)]
    for conjunction, j in conjunctions.items():
        out.append(f"conj({j}).")
        out += [f"cpre({j},{i})." for i in _numbered(conjunction, num)]
    for options, a in alternatives.items():
        out += [f"opt({a},{j})." for j in sorted(options)]
    out += clash_facts
    out += arms.facts
    out += [f"init({i})." for i in _numbered(task.init, num)]
    out += [f"goal({i})." for i in _numbered(task.goal, num)]
    out += [f"mutex({num[p]},{num[q]})." for p, q in prepared.mutexes]
    for g, group in enumerate(prepared.groups):
        out += [f"in({g},{i})." for i in _numbered(group.facts, num)]
        if group.exactly_one:
            out.append(f"eo({g}).")
    return Encoding("\n".join(out), classes, bool(arms.facts))


def _numbered(facts: Iterable[Atom], num: Mapping[Atom, int]) -> list[int]:
    """The numbers of the facts that are fluents, in order: the program's text, and so
    clasp's search and the plan it finds, must not depend on the order of a set, which
    changes from process to process with Python's string hashing."""
    return sorted(num[f] for f in facts if f in num)


def _clash_parts(
    actions: list[int], classes: Sequence[ActionClass], class_of: dict[int, int]
) -> tuple[list[int], list[int]]:
    """Split the actions into the classes all of whose members are among them, and the other
    actions: a clash names a whole class on `occ`, a lone member on `sel`."""
    chosen = set(actions)
    whole: list[int] = []
    lone: list[int] = []
    for k in sorted({class_of[i] for i in actions}):
        members = classes[k].members
        if all(i in chosen for i in members):
            whole.append(k)
        else:
            lone += [i for i in members if i in chosen]
    return whole, lone


class StepSolver:
    """One multi-shot clingo control over a task, grounded one step further when asked.

    clingo reads and grounds the base program in a thread of its own, which holds no lock
    while it works: the caller meanwhile bounds the horizon (`bound_horizon`), and the first
    use of `ctl` waits for it.  That hides reading the facts (about 15 ms) behind the
    landmarks: StackBlock-5 seeds 0-19 took 0.286 s (median of three runs) before, 0.273 s
    after, with the same 160 paper plans."""

    def __init__(
        self,
        prepared: Analysis,
        sequential: bool,
        options: Sequence[str],
        rule: ParallelRule = FREE,
    ) -> None:
        self.actions = prepared.task.actions
        self.sequential = sequential
        encoding = encode(prepared, sequential, rule)
        self.classes = encoding.classes
        self.init = prepared.task.init
        self.grounded = 0
        self.minimising = False
        self.conflicts = 0  # met by every solve call so far
        self.last_conflicts = 0  # met by the last one
        self.best_cost: list[int] = []  # of the last model found
        self.simplifying = False  # whether clasp simplifies the clauses (a hard search)
        self._ctl = clingo.Control([*options, "--warn=none"])
        self._load_error: BaseException | None = None
        self._loading: threading.Thread | None = threading.Thread(
            target=self._load, args=(encoding,), name="clingo-load", daemon=True
        )
        self._loading.start()

    def _load(self, encoding: Encoding) -> None:
        try:
            self._ctl.add("base", [], encoding.facts)
            self._ctl.add("base", [], files("llmmap.plan").joinpath("steps.lp").read_text())
            if encoding.arms:
                self._ctl.add("base", [], files("llmmap.plan").joinpath(ARMS_PROGRAM).read_text())
            self._ctl.ground([("base", []), ("check", [clingo.Number(0)])])
            self._ctl.assign_external(_external("query", 0), None)
        except BaseException as e:  # noqa: B036 - raised again in the thread that uses ctl
            self._load_error = e

    @property
    def ctl(self) -> clingo.Control:
        """The control, once its base program is loaded; raises what loading raised."""
        if self._loading is not None:
            self._loading.join()
            self._loading = None
        if self._load_error is not None:
            raise self._load_error
        return self._ctl

    def grow(self, horizon: int) -> None:
        parts = []
        for t in range(self.grounded + 1, horizon + 1):
            n = [clingo.Number(t)]
            parts += [("step", n), ("check", n)] + ([("sequential", n)] if self.sequential else [])
        if parts:
            self.ctl.ground(parts)
            # Externals start fixed to false; freed, each solve call sets them by assumption.
            for t in range(self.grounded + 1, horizon + 1):
                self.ctl.assign_external(_external("query", t), None)
                self.ctl.assign_external(_external("idle", t), None)
            self.grounded = horizon

    def solve(
        self, horizon: int, deadline: float, conflicts: int | None = None
    ) -> tuple[Outcome, Steps | None]:
        """Look for a plan of at most `horizon` steps before the deadline, and within the
        given number of conflicts; under a minimise statement, keep the best plan found, SAT
        only when it is proven best."""
        self.grow(horizon)
        if not self.simplifying and self.conflicts >= HARD_SEARCH_CONFLICTS:
            self.ctl.configuration.sat_prepro = HARD_SEARCH_SAT_PREPRO
            self.simplifying = True
        assumptions = [(_external("query", t), t == horizon) for t in range(self.grounded + 1)]
        assumptions += [(_external("idle", t), t > horizon) for t in range(1, self.grounded + 1)]
        # Only the last model counts: keep its atoms and read the plan off it once.
        found: list[Sequence[clingo.Symbol]] = []

        def on_model(model: clingo.Model) -> None:
            found.append(model.symbols(shown=True))
            self.best_cost = model.cost

        limits = self.ctl.configuration.solve
        limits.solve_limit = "umax" if conflicts is None else str(conflicts)
        with self.ctl.solve(assumptions=assumptions, on_model=on_model, async_=True) as handle:
            if not handle.wait(max(0.0, deadline - time.monotonic())):
                handle.cancel()
            result = handle.get()
        self.last_conflicts = int(self.ctl.statistics["solving"]["solvers"]["conflicts"])
        self.conflicts += self.last_conflicts
        best = self._steps(found[-1], horizon) if found else None
        if result.unsatisfiable:
            return Outcome.UNSAT, None
        # A minimisation is proven once its search space is exhausted; a conflict limit
        # stops it without an interruption.
        done = result.exhausted if self.minimising else not result.interrupted
        if best is not None and done:
            return Outcome.SAT, best
        return Outcome.UNKNOWN, best

    def fewest_actions(
        self, horizon: int, deadline: float, conflicts: int, plan_cost: Sequence[int]
    ) -> tuple[Outcome, Steps | None]:
        """Return a plan of `horizon` steps with fewer actions than the plan of `plan_cost`
        (with costs: less total cost, then fewer actions), or None when none was found; SAT
        when the plan returned, or else the given one, is proven to have the fewest, UNKNOWN
        when the conflicts (or the deadline) ran out first.

        Core-guided search (`usc`) proves it, often within a few hundred conflicts, but shows
        no plan until then; so it gets FEWEST_PROOF_SHARE of the least budget for a program of
        this size, and branch-and-bound, which finds fewer actions fast but rarely proves it,
        the rest (`_improve`).  The proof's budget does not grow with a long makespan search:
        where that search was long, the proof seldom succeeds, and its conflicts cost more
        than branch-and-bound's (each of its calls assumes every action absent again).  On
        dual-nicol StackBlock-8 in two piles (seeds 0-4, safe) a budget shared in proportion
        took 9.7 s CPU (median) for 238 actions in all, this one 8.0 s for 236; barman
        pfile01-001 90.6 s for 38 actions, this one 80.1 s for 36."""
        found_in = self.last_conflicts  # what finding the plan took the makespan search
        if not self.minimising:
            self.ctl.ground([("fewest", [clingo.Number(horizon)])])
            self.minimising = True
        self.ctl.configuration.solver.opt_strategy = "usc"
        least = min(conflicts, _least_fewest_conflicts(self))
        proof = max(1, int(least * FEWEST_PROOF_SHARE))
        outcome, steps = self.solve(horizon, deadline, proof)
        if outcome is not Outcome.UNKNOWN:
            return outcome, steps
        cost = list(self.best_cost if steps is not None else plan_cost)
        first = max(least, found_in)
        return self._improve(horizon, deadline, conflicts - proof, first, cost, steps)

    def _improve(
        self,
        horizon: int,
        deadline: float,
        conflicts: int,
        first: int,
        best_cost: list[int],
        best: Steps | None,
    ) -> tuple[Outcome, Steps | None]:
        """Branch-and-bound in rounds within `conflicts` in all, each round asking for a plan
        better than the best so far (of `best_cost`) within `first` conflicts (at least what
        the makespan search took to find its plan); a round that finds no better plan ends the
        search, and one that exhausts its search proves the best plan.  Barman pfile01-001 in
        one call of the whole budget found its best plan (36 actions) 7 s into a 35 s search;
        in rounds of 18 631 conflicts the search took 14 s for the same 36 (19 s with rounds
        doubling in length).  On dual-nicol StackBlock-8 (two piles, seeds 0-4, safe) the
        action counts stayed the same, the planner's CPU median 8.0 s against 7.4 s."""
        self.ctl.configuration.solver.opt_strategy = "bb,hier"
        limits = self.ctl.configuration.solve
        spent = 0
        try:
            while spent < conflicts and time.monotonic() < deadline:
                # Only a strictly better plan counts: the last level (actions) one less.
                bound = [*best_cost[:-1], best_cost[-1] - 1]
                limits.opt_mode = "opt," + ",".join(map(str, bound))
                limit = max(1, min(conflicts - spent, first))
                outcome, better = self.solve(horizon, deadline, limit)
                spent += self.last_conflicts
                if outcome is Outcome.UNSAT:
                    return Outcome.SAT, best
                if better is None:
                    break
                best, best_cost = better, list(self.best_cost)
                if outcome is Outcome.SAT:
                    return outcome, best
        finally:
            limits.opt_mode = "opt"
        return Outcome.UNKNOWN, best

    def _steps(self, symbols: Sequence[clingo.Symbol], horizon: int) -> Steps:
        """Read the plan off a model: the classes chosen per step, and of each the member that
        applies in the state the steps before lead to."""
        chosen: list[list[int]] = [[] for _ in range(horizon)]
        for s in symbols:
            k, t = (x.number for x in s.arguments)
            if t <= horizon:
                chosen[t - 1].append(k)
        state = self.init
        steps: Steps = []
        for classes in chosen:
            step = [self._member(k, state) for k in classes]
            state = apply_step(state, step)
            if step:
                steps.append(sorted(step, key=lambda a: (a.hands, a.name, a.args)))
        return steps

    def _member(self, k: int, state: frozenset[Atom]) -> GroundAction:
        members = self.classes[k].members
        applicable = [self.actions[i] for i in members if self.actions[i].pre <= state]
        if len(applicable) != 1:
            raise PlannerCrashed(
                f"the encoding chose a class of {len(members)} actions of which "
                f"{len(applicable)} apply"
            )
        return applicable[0]


def _least_fewest_conflicts(solver: StepSolver) -> int:
    rules = solver.ctl.statistics["problem"]["lp"]["rules"]
    return int(FEWEST_MIN_CONFLICTS * min(1.0, FEWEST_REFERENCE_RULES / max(rules, 1.0)))


def _weight(steps: Steps, prepared: Analysis) -> tuple[int, int]:
    """What the minimisation compares: total cost (0 without costs), then actions."""
    actions = [a for step in steps for a in step]
    if prepared.costs is None:
        return 0, len(actions)
    cost_of = dict(zip(prepared.task.actions, prepared.costs, strict=True))
    return sum(cost_of[a] for a in actions), len(actions)


def _slice(solver: StepSolver, deadline: float) -> tuple[float, int]:
    """Return when a call in search of any plan stops, and within how many conflicts."""
    now = time.monotonic()
    return now + (deadline - now) / 2, max(PROBE_MIN_CONFLICTS, solver.conflicts)


def _external(name: str, t: int) -> clingo.Symbol:
    return clingo.Function(name, [clingo.Number(t)])


@dataclass
class _Search:
    """What the search over horizons has proven, and the best plan it found."""

    lower_bound: int
    best: Steps | None = None

    @property
    def optimal(self) -> bool:
        return self.best is not None and len(self.best) <= self.lower_bound


class StepPlanner:
    """Raise the horizon from the lower bound until a plan exists.

    Past the horizon cap (by default one step per fluent fact, or the number of states when
    that is smaller and so proves it) the problem counts as unsolvable.  A horizon that takes
    long while no plan is known yet (`_slice`) gets interrupted and a longer one is tried for
    any plan, so a tight time limit may still give a plan (not proven optimal).  Minimising
    actions at the optimal makespan gets `fewest_share` of the conflicts the search met (at
    least FEWEST_MIN_CONFLICTS; none when 0) within the time limit; `stats.actions_minimal`
    says whether it finished.  A plan whose fewest actions are not proven then loses every
    action it can do without (`llmmap.plan.elimination`), which never lengthens it.
    Core-guided optimisation (`usc`) proved the fewest actions on StackBlock-5 in 0.01-0.2 s
    where branch-and-bound took up to 5 s.  clasp's `tweety` configuration was about 10 %
    faster than `jumpy` and the default on the stacking fixtures, within the noise of a
    shared machine.  Its restarts are replaced by the dynamic ones of clasp's `trendy`
    configuration (`restarts`): proving barman pfile01-001's makespan 31 took 9-14 % less CPU
    time in two paired runs (76 s against 89 s, 90 s against 98 s, the machine busy), and the
    StackBlock-5 median was unchanged; `trendy` itself was faster on barman but about 8 %
    slower on StackBlock-5.  What makes it faster on barman is its clause simplification,
    which a search gets once it has met HARD_SEARCH_CONFLICTS.  The ground program's choice
    and cardinality rules stay as they are instead of being rewritten into plain rules
    (`--trans-ext=no`): about 7 % less CPU time on StackBlock-5 in three paired runs, the IPC
    instances unchanged."""

    name = "optimal"
    sequential = False

    def __init__(
        self,
        configuration: str = "tweety",
        max_horizon: int | None = None,
        fewest_share: float = FEWEST_SHARE,
        restarts: str | None = "D,100,0.7",
    ) -> None:
        self.options = [f"--configuration={configuration}", "--trans-ext=no"]
        if restarts is not None:
            self.options.append(f"--restarts={restarts}")
        self.max_horizon = max_horizon
        self.fewest_share = fewest_share

    def solve(
        self, domain: Domain, problem: Problem, timeout: float, rule: ParallelRule = FREE
    ) -> ParallelPlan:
        """Plan in a child process killed at the time limit: clingo's grounding cannot be
        interrupted, and a fresh process keeps no state from earlier calls (which slowed
        later calls by about 20 % in one long-running process)."""
        start = time.monotonic()
        soft = timeout - min(HARD_MARGIN_S, SOFT_SHARE * timeout)
        plan = run_with_deadline(
            self._solve_in_child,
            domain,
            problem,
            soft,
            timeout,
            rule,
            timeout=timeout,
            label=self.name,
        )
        stats = plan.stats.model_copy(update={"planner_s": time.monotonic() - start})
        return plan.model_copy(update={"stats": stats})

    def _solve_in_child(
        self, domain: Domain, problem: Problem, timeout: float, limit: float, rule: ParallelRule
    ) -> ParallelPlan:
        return self.solve_here(domain, problem, timeout, limit, rule, keep=_LEFT_FOR_EXIT)

    def solve_here(
        self,
        domain: Domain,
        problem: Problem,
        timeout: float,
        limit: float | None = None,
        rule: ParallelRule = FREE,
        keep: list[object] | None = None,
    ) -> ParallelPlan:
        """Plan in this process, stopping by the time limit as far as clingo allows; `limit`
        is the limit the caller set (at which the process is killed), for the message when no
        plan comes in time, and half the margin up to it is left to the action elimination.
        The task and the clingo control go to `keep` when given, instead of being freed on
        return."""
        start = time.monotonic()
        deadline = start + timeout
        mode = rule.mode
        analysis = analyse(domain, problem)
        if keep is not None:
            keep.append(analysis)
        if analysis.task.goal <= analysis.task.init:
            return plan_from_steps([], self._stats(start, True, 0, True, mode))
        try:
            solver = StepSolver(analysis, self.sequential, self.options, rule)
            if keep is not None:
                keep.append(solver)
            prepared = bound_horizon(analysis, self.max_horizon)  # while clingo loads
            search = self._search(solver, prepared, deadline)
            steps = search.best
            # One action per step at the fewest steps is already the fewest actions.
            fewest = self.sequential and search.optimal
            cost_minimal = False
            if steps is not None and search.optimal and not self.sequential and self.fewest_share:
                budget = max(
                    _least_fewest_conflicts(solver), int(self.fewest_share * solver.conflicts)
                )
                weight = _weight(steps, prepared)
                plan_cost = weight[0 if prepared.costs is not None else 1 :]
                outcome, fewer = solver.fewest_actions(len(steps), deadline, budget, plan_cost)
                if fewer is not None and _weight(fewer, prepared) <= weight:
                    steps = fewer
                # With costs, the fewest actions come second: proven only with the cost.
                fewest = outcome is Outcome.SAT and prepared.costs is None
                cost_minimal = outcome is Outcome.SAT and prepared.costs is not None
        except RuntimeError as e:  # clingo reports its own failures as RuntimeError
            raise PlannerCrashed(f"clingo failed: {e}") from e
        if steps is not None and not (fewest or cost_minimal):
            # A search cut by the time limit leaves the plan most likely to carry actions it
            # does not need: the elimination may use half the margin before the hard limit.
            until = max(deadline, start + (timeout + limit) / 2) if limit else deadline
            task = analysis.task
            # It may empty steps, down to the lower bound, which then proves the makespan.
            search.best = steps = drop_redundant_actions(task.init, task.goal, steps, rule, until)
        if steps is None:
            if search.lower_bound > prepared.cap:
                raise Unsolvable(self._cap_message(prepared))
            raise PlannerTimeout(
                f"no plan within the {limit or timeout:g} s limit; none has fewer than "
                f"{search.lower_bound} steps"
            )
        bound = min(search.lower_bound, len(steps))
        stats = self._stats(start, search.optimal, bound, fewest, mode)
        if prepared.costs is not None:
            cost = _weight(steps, prepared)[0]
            stats = stats.model_copy(update={"cost": cost, "cost_minimal": cost_minimal})
        return plan_from_steps(steps, stats)

    def _search(self, solver: StepSolver, prepared: Prepared, deadline: float) -> _Search:
        start = prepared.fewest_actions if self.sequential else prepared.lower_bound
        search = _Search(start)
        # clingo grounds the first steps, while they still bring new atoms, several times
        # faster in one call than one by one (0.17 s against 0.55 s for 11 steps of a
        # StackBlock-5); grounding FIRST_STEPS_AHEAD steps past the relaxed saturation cut
        # the total planner time on StackBlock-5 seeds 0-19 by 15 %, and 0, 4, 6, 10 or 14
        # steps helped less.
        solver.grow(min(prepared.cap, max(start, prepared.saturation + FIRST_STEPS_AHEAD)))
        probe = start
        while not search.optimal and search.lower_bound <= prepared.cap:
            if time.monotonic() >= deadline:
                break
            if search.best is not None:
                outcome, steps = solver.solve(search.lower_bound, deadline)
            else:
                outcome, steps = solver.solve(search.lower_bound, *_slice(solver, deadline))
            if outcome is Outcome.UNSAT:
                search.lower_bound += 1
            elif outcome is Outcome.SAT:
                search.best = steps
            elif search.best is None:
                probe = min(prepared.cap, max(probe, search.lower_bound) + max(2, probe // 2))
                if probe > search.lower_bound:
                    self._probe(solver, search, probe, deadline)
        return search

    @staticmethod
    def _probe(solver: StepSolver, search: _Search, horizon: int, deadline: float) -> None:
        outcome, steps = solver.solve(horizon, *_slice(solver, deadline))
        if outcome is Outcome.SAT:
            search.best = steps
        elif outcome is Outcome.UNSAT:
            # No plan of `horizon` steps means none shorter either: empty steps pad any plan.
            search.lower_bound = max(search.lower_bound, horizon + 1)

    def _stats(
        self, start: float, optimal: bool, lower_bound: int, fewest: bool, mode: str
    ) -> PlanStats:
        return PlanStats(
            planner=self.name,
            planner_s=time.monotonic() - start,
            makespan_optimal=optimal,
            makespan_lower_bound=lower_bound,
            actions_minimal=fewest,
            parallel=mode,
        )

    @staticmethod
    def _cap_message(prepared: Prepared) -> str:
        if prepared.cap_proven:
            return (
                f"no plan exists: none has up to {prepared.cap} steps, and a shortest plan "
                "never visits a state twice"
            )
        return (
            f"no plan of up to {prepared.cap} steps (the horizon cap); treated as "
            "unsolvable, not proven"
        )


class OptimalPlanner(StepPlanner):
    """Fewest parallel steps (both hands at once), then fewest actions at that makespan."""

    name = "optimal"
    sequential = False


class SequentialPlanner(StepPlanner):
    """Fewest actions, one per step: the LLM+P ablation, whose step count is N+P."""

    name = "sequential"
    sequential = True
