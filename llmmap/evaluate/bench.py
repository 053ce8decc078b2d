"""The bench: every (method, model, family, seed) instance planned, executed and recorded.

Each instance runs in a worker and comes back as one record; the main process alone writes
the store, so a crash loses at most the instances in flight, and `resume` skips every
instance the store already holds.  Failures of any kind are results, never a stopped bench."""

from __future__ import annotations

import os
import socket
import time
from collections.abc import Sequence
from contextlib import closing
from datetime import UTC, datetime
from pathlib import Path
from typing import Any, Literal

from pydantic import model_validator
from rich.console import Console
from rich.progress import (
    BarColumn,
    MofNCompleteColumn,
    Progress,
    TextColumn,
    TimeElapsedColumn,
    TimeRemainingColumn,
)

from llmmap.errors import InputError, LlmmapError, PlanningError
from llmmap.evaluate.executors import Executor
from llmmap.evaluate.metrics import LLM_DIRECT, LLM_MAP, LLM_P
from llmmap.evaluate.store import RESULTS, Instance, InstanceRecord, StoreWriter, read_records
from llmmap.formats import read_json_model, write_json_model
from llmmap.llm.base import CallRecord
from llmmap.llm.registry import Constrain, LlmOptions, is_builtin
from llmmap.pipeline import DEFAULT_PLANNER, PlanningRun, plan_task, plan_task_directly
from llmmap.plan.parallel import DEFAULT_MODE, ParallelMode
from llmmap.plan.planners import DEFAULT_TIMEOUT_S
from llmmap.problem.llm_writer import WriterMode
from llmmap.problem.repair import DEFAULT_MAX_REPAIRS, Attempt, RepairFailed
from llmmap.scene.cells import DEFAULT_CELL
from llmmap.scene.model import Frozen
from llmmap.tasks.model import Task
from llmmap.tasks.registry import FAMILIES, family_spec, generate, is_stackblock_form

MANIFEST = "bench.json"
SEQUENTIAL = "sequential"
MAX_REASON = 500  # characters of a failure reason kept in the record; the log has the rest


class Method(Frozen):
    description: str
    planner: str | None = None  # a fixed planner; None: the bench's --planner
    direct: bool = False  # the LLM writes the plan itself, so a model is required


METHODS: dict[str, Method] = {
    LLM_MAP: Method(description="the LLM writes the problem; the multi-agent planner plans it"),
    LLM_P: Method(
        description="the same problem, planned sequentially, one action per step (ablation)",
        planner=SEQUENTIAL,
    ),
    LLM_DIRECT: Method(description="the LLM writes the two-hand plan itself", direct=True),
}


class Settings(Frozen):
    """What decides a store's results: fixed when the store is made, checked on resume."""

    planner: str = DEFAULT_PLANNER  # LLM+MAP's planner
    timeout_s: float = DEFAULT_TIMEOUT_S
    max_repairs: int = DEFAULT_MAX_REPAIRS
    llm_mode: WriterMode = WriterMode.PROBLEM
    constrain: Constrain = "auto"
    execute: Literal["symbolic", "sim"] = "symbolic"  # sim: also run each plan in physics
    parallel: ParallelMode = DEFAULT_MODE  # the step rule of planner and executor
    cell: str = DEFAULT_CELL  # the robot cell every task is generated on


class Manifest(Frozen):
    format: Literal["llmmap.bench/1"] = "llmmap.bench/1"
    settings: Settings

    @model_validator(mode="before")
    @classmethod
    def _free_before_the_option(cls, data: Any) -> Any:
        """A store made before `--parallel` existed was planned and judged under `free`."""
        settings = data.get("settings") if isinstance(data, dict) else None
        if isinstance(settings, dict) and "parallel" not in settings:
            data = {**data, "settings": {**settings, "parallel": "free"}}
        return data


class Job(Frozen):
    instance: Instance
    settings: Settings
    llm: LlmOptions  # how to reach the model (server, request timeout): free to change


class Outcome(Frozen):
    record: InstanceRecord
    calls: tuple[CallRecord, ...] = ()


def planner_of(method: str, settings: Settings) -> str | None:
    spec = METHODS[method]
    return None if spec.direct else spec.planner or settings.planner


def instances(
    methods: Sequence[str], models: Sequence[str], families: Sequence[str], runs: int
) -> list[Instance]:
    """Seed by seed, so that a bench stopped early still has whole instances to compare;
    LLM-direct with the builtin writer is left out, as it has no model to write a plan."""
    unknown = [n for n in methods if n not in METHODS]
    if unknown:
        raise InputError(f"unknown method {unknown[0]!r}; choose from: {', '.join(METHODS)}")
    for family in families:
        try:
            family_spec(family)
        except InputError:
            if family in FAMILIES or is_stackblock_form(family):
                raise  # a known form, with something else wrong
            raise InputError(
                f"unknown family {family!r}; choose from: {', '.join(FAMILIES)}, "
                "stackblock-NxK, stackblock-A+B"
            ) from None
    if runs < 1:
        raise InputError(f"--runs must be at least 1, got {runs}")
    return [
        Instance(method=method, model=model, family=family, seed=seed)
        for seed in range(runs)
        for family in families
        for model in models
        for method in methods
        if not (METHODS[method].direct and is_builtin(model))
    ]


def run_instance(job: Job) -> Outcome:
    """Plan one instance and judge it against the true goal; never raises an Exception."""
    start = time.perf_counter()
    instance = job.instance
    try:
        run = _run(_task(job), job)
    except RepairFailed as e:
        calls = _calls(e.attempts)
        return Outcome(
            record=_record(
                job,
                time.perf_counter() - start,
                calls,
                failure_kind=f"RepairFailed/{e.attempts[-1].stage}"
                if e.attempts
                else "RepairFailed",
                failure=_one_line(e),
                llm_s=sum(a.llm_s for a in e.attempts),
                planner_s=sum(a.planner_s for a in e.attempts),
                attempts=len(e.attempts),
            ),
            calls=calls,
        )
    except LlmmapError as e:
        # Raised outside the repair loop: by the builtin writer, its planner, or the backend.
        planner_failed = is_builtin(instance.model) and isinstance(e, PlanningError)
        wall = time.perf_counter() - start
        return Outcome(
            record=_record(
                job,
                wall,
                (),
                failure_kind=type(e).__name__,
                failure=_one_line(e),
                llm_s=0.0 if planner_failed else None,
                planner_s=wall if planner_failed else None,
            )
        )
    except Exception as e:  # a bug must cost one instance, not the bench
        return Outcome(
            record=_record(
                job,
                time.perf_counter() - start,
                (),
                failure_kind=f"crash/{type(e).__name__}",
                failure=_one_line(e),
                llm_s=None,
                planner_s=None,
            )
        )
    calls = _calls(run.attempts)
    report = run.report
    simulated = _simulated(run, job) if job.settings.execute == "sim" else {}
    return Outcome(
        record=_record(
            job,
            time.perf_counter() - start,
            calls,
            success=report.success,
            failure_kind=None if report.success else f"execution/{report.failure.rule}",
            failure=None if report.success else _one_line(report.failure),
            llm_s=run.writer_s,
            planner_s=run.planner_s,
            steps=run.plan.makespan,
            actions=len(run.plan.actions),
            makespan_optimal=run.plan.stats.makespan_optimal,
            attempts=len(run.attempts),
            **simulated,
        ),
        calls=calls,
    )


def _task(job: Job) -> Task:
    return generate(job.instance.family, job.instance.seed, job.settings.cell)


def _simulated(run: PlanningRun, job: Job) -> dict[str, object]:
    """The simulator's verdict on the plan (no pictures), as the record's sim_ fields."""
    from llmmap.simulate import simulator

    try:
        report = simulator().simulate(_task(job), run.plan)
    except LlmmapError as e:
        return {"sim_success": False, "sim_failure": _one_line(e)}
    return {
        "sim_success": report.success,
        "sim_failure": _one_line(report.failures[0]) if report.failures else None,
        "sim_arm_arm_contacts": report.arm_arm_contacts,
        "sim_s": report.sim_s,
    }


def _run(task: Task, job: Job) -> PlanningRun:
    instance, settings = job.instance, job.settings
    options = job.llm.model_copy(update={"constrain": settings.constrain})
    if METHODS[instance.method].direct:
        return plan_task_directly(task, instance.model, options, settings.parallel)
    return plan_task(
        task,
        llm=instance.model,
        planner=planner_of(instance.method, settings),
        timeout=settings.timeout_s,
        llm_options=options,
        llm_mode=settings.llm_mode,
        max_repairs=settings.max_repairs,
        parallel=settings.parallel,
    )


def _calls(attempts: Sequence[Attempt]) -> tuple[CallRecord, ...]:
    return tuple(a.call for a in attempts if a.call is not None)


def _tokens(calls: Sequence[CallRecord], field: str) -> int | None:
    known = [n for c in calls if (n := getattr(c.completion, field)) is not None]
    return sum(known) if known else None


def _one_line(reason: object) -> str:
    text = " ".join(str(reason).split()) or type(reason).__name__
    return text if len(text) <= MAX_REASON else text[: MAX_REASON - 1] + "…"


def _record(
    job: Job, total_s: float, calls: Sequence[CallRecord], success: bool = False, **fields
) -> InstanceRecord:
    instance = job.instance
    return InstanceRecord(
        **instance.model_dump(),
        planner=planner_of(instance.method, job.settings),
        success=success,
        total_s=total_s,
        prompt_tokens=_tokens(calls, "prompt_tokens"),
        completion_tokens=_tokens(calls, "completion_tokens"),
        worker=f"{socket.gethostname()}:{os.getpid()}",
        finished=datetime.now(UTC).isoformat(timespec="seconds"),
        **fields,
    )


def _check_manifest(root: Path, settings: Settings) -> None:
    path = root / MANIFEST
    if not path.exists():
        write_json_model(path, Manifest(settings=settings))
        return
    stored = read_json_model(path, Manifest, "bench manifest").settings
    changed = [
        f"{name} {getattr(stored, name)!r} → {getattr(settings, name)!r}"
        for name in Settings.model_fields
        if getattr(stored, name) != getattr(settings, name)
    ]
    if changed:
        raise InputError(
            f"{root} was benched with other settings ({'; '.join(changed)}); "
            "use the same settings to resume it, or another --out"
        )


class BenchRun(Frozen):
    ran: int
    skipped: int  # done before, by an earlier run of the same store
    retried: int = 0  # failed before, run again


def bench(
    root: str | Path,
    todo: Sequence[Instance],
    settings: Settings,
    llm: LlmOptions,
    executor: Executor,
    resume: bool = False,
    console: Console | None = None,
    retry: Sequence[str] | None = None,
) -> BenchRun:
    """Run every instance the store does not hold yet, appending each record as it finishes.

    With `retry`, resuming also runs again the failed instances whose failure kind starts
    with one of its prefixes (every failed one for an empty list), e.g. "RepairFailed/llm" after
    a server went down; their new records replace the old ones."""
    root = Path(root)
    with StoreWriter(root) as store:
        held = read_records(root) if (root / RESULTS).exists() else []
        if held and not resume:
            raise InputError(
                f"{root} already holds {len(held)} results; pass --resume to continue it, "
                "or choose another --out"
            )
        _check_manifest(root, settings)
        wanted = set(todo)
        again = [r.instance for r in held if r.instance in wanted and _retried(r, retry)]
        store.drop(again)
        done = {r.instance for r in held} - set(again)
        jobs = [Job(instance=i, settings=settings, llm=llm) for i in todo if i not in done]
        columns = (
            TextColumn("{task.description}"),
            BarColumn(),
            MofNCompleteColumn(),
            TextColumn("[green]✓ {task.fields[ok]}[/] [red]✗ {task.fields[failed]}[/]"),
            TimeElapsedColumn(),
            TextColumn("ETA"),
            TimeRemainingColumn(),
        )
        ok = failed = 0
        with (
            Progress(*columns, console=console) as progress,
            closing(executor.map(run_instance, jobs)) as outcomes,
        ):
            bar = progress.add_task("bench", total=len(jobs), ok=0, failed=0)
            for outcome in outcomes:
                record = outcome.record
                log = store.write_log(record.instance, outcome.calls)
                store.append(record.model_copy(update={"log": log}))
                ok, failed = ok + record.success, failed + (not record.success)
                progress.update(bar, advance=1, ok=ok, failed=failed)
    return BenchRun(ran=len(jobs), skipped=len(todo) - len(jobs), retried=len(again))


def _retried(record: InstanceRecord, prefixes: Sequence[str] | None) -> bool:
    if prefixes is None or record.success:
        return False
    kind = record.failure_kind or ""
    return any(kind.startswith(p) for p in prefixes) if prefixes else True
