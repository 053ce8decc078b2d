"""The paper's metrics (section IV-B and the ablation), as pure functions on bench records.

A competitor is a method with a model ("llm+map" with "openai:gpt-4o"); an instance is a
(family, seed) pair, which every competitor of a bench plans.  N is a plan's number of
planning steps: its makespan, the number of parallel steps (for LLM+P's sequential plan,
its length).

Planning Time  PT = LLM s + planner s, per record; for LLM+MAP and LLM+P split into the
               two, for LLM-direct all LLM.  Reported as mean ± sample std (n − 1) over the
               runs of a family, failed ones included (the time was spent), leaving out
               runs whose split is unknown (an unexpected crash).
Success Rate   SR = 100 % · (runs the executor verdict calls a success) / (runs).
Group Debits   per instance, among the competitors that succeeded: the champion (fewest
               steps, N*) gets 0, every other one N − N*; ties share the 0.  Failed
               competitors get no debit.  Reported as the distribution per family.
PSRR           per instance and model where both LLM+P and LLM+MAP succeeded:
               (N+P − N+MAP) / N+P · 100 %.  Reported as mean ± std per family.
"""

from __future__ import annotations

import statistics
from collections import Counter, defaultdict
from collections.abc import Iterable, Sequence

from llmmap.evaluate.store import InstanceRecord
from llmmap.scene.model import Frozen
from llmmap.tasks.registry import FAMILIES

LLM_MAP = "llm+map"
LLM_P = "llm+p"
LLM_DIRECT = "llm-direct"
METHOD_ORDER = (LLM_DIRECT, LLM_P, LLM_MAP)  # baselines first, as in Table III


class Competitor(Frozen):
    method: str
    model: str

    @property
    def label(self) -> str:
        return f"{self.method} ({self.model})"


class Stat(Frozen):
    """Mean ± sample standard deviation of n values (std 0 for a single value)."""

    mean: float
    std: float
    n: int

    def __str__(self) -> str:
        return f"{self.mean:.2f} ± {self.std:.2f}"


class Rate(Frozen):
    successes: int
    n: int

    @property
    def percent(self) -> float:
        return 100.0 * self.successes / self.n

    def __str__(self) -> str:
        return f"{self.percent:.1f}"


class TimeCell(Frozen):
    competitor: Competitor
    family: str
    total: Stat  # PT = LLM + planner
    llm: Stat
    planner: Stat
    wall: Stat  # the instance's wall time: PT plus checking the problem and executing the plan


class RateCell(Frozen):
    competitor: Competitor
    family: str
    rate: Rate


class Debit(Frozen):
    competitor: Competitor
    family: str
    seed: int
    steps: int
    champion_steps: int

    @property
    def debit(self) -> int:
        return self.steps - self.champion_steps


class Reduction(Frozen):
    """One PSRR value: LLM+MAP's steps against LLM+P's on one instance with one model."""

    model: str
    family: str
    seed: int
    steps_p: int
    steps_map: int

    @property
    def percent(self) -> float:
        return 100.0 * (self.steps_p - self.steps_map) / self.steps_p


class FailureCount(Frozen):
    competitor: Competitor
    family: str
    kind: str
    count: int
    example: str  # the first reason of this kind, to show what it looks like


def stat(values: Iterable[float]) -> Stat | None:
    values = list(values)
    if not values:
        return None
    std = statistics.stdev(values) if len(values) > 1 else 0.0
    return Stat(mean=statistics.fmean(values), std=std, n=len(values))


def competitor(record: InstanceRecord) -> Competitor:
    return Competitor(method=record.method, model=record.model)


def competitors(records: Iterable[InstanceRecord]) -> list[Competitor]:
    """The competitors present, baselines first, then by model as given."""
    found = list(dict.fromkeys(competitor(r) for r in records))

    def rank(c: Competitor) -> tuple[int, int]:
        order = METHOD_ORDER.index(c.method) if c.method in METHOD_ORDER else len(METHOD_ORDER)
        return order, found.index(c)

    return sorted(found, key=rank)


def families(records: Iterable[InstanceRecord]) -> list[str]:
    """The families present, in the registry's (the paper's) order."""
    present = {r.family for r in records}
    known = [f for f in FAMILIES if f in present]
    return known + sorted(present - set(known))


def _by_cell(
    records: Iterable[InstanceRecord],
) -> dict[tuple[Competitor, str], list[InstanceRecord]]:
    cells: dict[tuple[Competitor, str], list[InstanceRecord]] = defaultdict(list)
    for r in records:
        cells[competitor(r), r.family].append(r)
    return cells


def success_rates(records: Sequence[InstanceRecord]) -> list[RateCell]:
    return [
        RateCell(competitor=c, family=f, rate=Rate(successes=sum(r.success for r in rs), n=len(rs)))
        for (c, f), rs in _by_cell(records).items()
    ]


def sim_success_rates(records: Sequence[InstanceRecord]) -> list[RateCell]:
    """Success on the simulated arms, over the records that were simulated."""
    simulated = [r for r in records if r.sim_success is not None]
    return [
        RateCell(
            competitor=c, family=f, rate=Rate(successes=sum(r.sim_success for r in rs), n=len(rs))
        )
        for (c, f), rs in _by_cell(simulated).items()
    ]


def planning_times(records: Sequence[InstanceRecord]) -> list[TimeCell]:
    cells = []
    for (c, f), rs in _by_cell(records).items():
        timed = [r for r in rs if r.llm_s is not None and r.planner_s is not None]
        total = stat(r.llm_s + r.planner_s for r in timed)
        if total is None:
            continue
        cells.append(
            TimeCell(
                competitor=c,
                family=f,
                total=total,
                llm=stat(r.llm_s for r in timed),
                planner=stat(r.planner_s for r in timed),
                wall=stat(r.total_s for r in timed),
            )
        )
    return cells


def group_debits(records: Sequence[InstanceRecord]) -> list[Debit]:
    """Every successful competitor's debit on every instance."""
    groups: dict[tuple[str, int], list[InstanceRecord]] = defaultdict(list)
    for r in records:
        if r.success and r.steps is not None:
            groups[r.family, r.seed].append(r)
    debits = []
    for (family, seed), rs in groups.items():
        champion = min(r.steps for r in rs)
        debits += [
            Debit(
                competitor=competitor(r),
                family=family,
                seed=seed,
                steps=r.steps,
                champion_steps=champion,
            )
            for r in rs
        ]
    return debits


def debit_histogram(debits: Iterable[Debit]) -> dict[tuple[Competitor, str], Counter[int]]:
    """How often each competitor had each debit, per family: the bars of Fig. 4."""
    counts: dict[tuple[Competitor, str], Counter[int]] = defaultdict(Counter)
    for d in debits:
        counts[d.competitor, d.family][d.debit] += 1
    return counts


def reductions(records: Sequence[InstanceRecord]) -> list[Reduction]:
    """PSRR on every instance and model where both LLM+P and LLM+MAP succeeded."""
    steps: dict[tuple[str, str, str, int], int] = {}
    for r in records:
        if r.success and r.steps is not None and r.method in (LLM_P, LLM_MAP):
            steps[r.method, r.model, r.family, r.seed] = r.steps
    return [
        Reduction(model=model, family=family, seed=seed, steps_p=n_p, steps_map=n_map)
        for (method, model, family, seed), n_p in steps.items()
        if method == LLM_P
        and (n_map := steps.get((LLM_MAP, model, family, seed))) is not None
        and n_p > 0  # an empty plan (goal true at the start) has nothing to reduce
    ]


def failures(records: Sequence[InstanceRecord]) -> list[FailureCount]:
    counts: dict[tuple[Competitor, str, str], list[InstanceRecord]] = defaultdict(list)
    for r in records:
        if not r.success:
            counts[competitor(r), r.family, r.failure_kind or "unknown"].append(r)
    return [
        FailureCount(competitor=c, family=f, kind=kind, count=len(rs), example=rs[0].failure or "")
        for (c, f, kind), rs in sorted(
            counts.items(), key=lambda item: (item[0][0].label, item[0][1], -len(item[1]))
        )
    ]
