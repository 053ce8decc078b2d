"""The result store of a bench: one JSON Lines file of instance records, and per-instance logs.

Layout of a store directory DIR:

    DIR/bench.json       the settings every record was made with (written once)
    DIR/results.jsonl    one InstanceRecord per line, in the order instances finished
    DIR/logs/NAME.jsonl  the prompts and answers of one instance (CallRecords), if it had any

Only the bench's main process writes, one whole line per `write` followed by `fsync`, so a
record is on disk before the next instance is counted.  A record counts once its newline is
written: a crash can leave at most one unterminated tail, which readers skip and the next
writer cuts off.  A lock file keeps a second bench from writing the same store."""

from __future__ import annotations

import fcntl
import hashlib
import os
import re
from collections.abc import Iterable
from pathlib import Path
from types import TracebackType
from typing import Literal

from pydantic import ValidationError

from llmmap.errors import InputError
from llmmap.llm.base import CallRecord
from llmmap.scene.model import Frozen

RECORD_FORMAT = "llmmap.bench-record/1"
RESULTS = "results.jsonl"
LOGS = "logs"
LOCK = ".lock"


class Instance(Frozen):
    """One unit of work: a method with a model on one seeded task."""

    method: str
    model: str
    family: str
    seed: int

    @property
    def slug(self) -> str:
        """A file name for the instance: readable, and unique thanks to a short hash."""
        readable = re.sub(r"[^A-Za-z0-9._+-]+", "-", f"{self.method}_{self.model}")[:60]
        digest = hashlib.sha1(self.model_dump_json().encode()).hexdigest()[:8]
        return f"{readable}_{self.family}_{self.seed}_{digest}"


class InstanceRecord(Frozen):
    """What one instance gave: the executor's verdict against the true goal, and its costs.

    Timings are seconds: `llm_s` the model's (the builtin writer's, for `builtin`),
    `planner_s` the planner's, `total_s` the wall time of the whole instance.  `llm_s` and
    `planner_s` are None when the run ended before it could say how its time split (an
    unexpected crash).  `steps` is the plan's makespan (parallel steps; for a sequential
    plan its length) and `actions` its action count, whenever a plan was produced, even one
    the executor rejected."""

    format: Literal["llmmap.bench-record/1"] = RECORD_FORMAT
    method: str
    model: str
    family: str
    seed: int
    planner: str | None  # None for llm-direct, which uses no planner
    success: bool
    failure_kind: str | None = None  # e.g. execution/goal, RepairFailed/pddl, crash/KeyError
    failure: str | None = None  # the one-line reason
    llm_s: float | None
    planner_s: float | None
    total_s: float
    steps: int | None = None
    actions: int | None = None
    makespan_optimal: bool = False
    attempts: int = 0  # LLM requests (1 + repairs); 0 for the builtin writer
    prompt_tokens: int | None = None  # None: no call reported its token counts
    completion_tokens: int | None = None
    # With `bench --execute sim`: the simulator's verdict beside the executor's (None: not
    # simulated, e.g. no plan); `success` stays the executor's.
    sim_success: bool | None = None
    sim_failure: str | None = None  # the first failure line of the simulator's report
    sim_arm_arm_contacts: int | None = None
    sim_s: float | None = None  # simulated seconds the plan took
    log: str | None = None  # path of the instance's call log, relative to the store
    worker: str = ""  # host:pid that ran it
    finished: str = ""  # ISO 8601, UTC

    @property
    def instance(self) -> Instance:
        return Instance(method=self.method, model=self.model, family=self.family, seed=self.seed)


def read_records(root: str | Path) -> list[InstanceRecord]:
    """Load every complete record of a store; a missing store is an InputError.

    An unterminated last line is an interrupted write and is skipped; any other bad line,
    or two records of one instance, means the file was edited or merged, and is an error."""
    path = Path(root) / RESULTS
    try:
        data = path.read_bytes()
    except FileNotFoundError:
        raise InputError(f"no bench results in {root} (expected {path})") from None
    complete = data[: data.rfind(b"\n") + 1]
    records: list[InstanceRecord] = []
    seen: dict[Instance, int] = {}
    for number, line in enumerate(complete.decode().splitlines(), 1):
        if not line.strip():
            continue
        try:
            record = InstanceRecord.model_validate_json(line)
        except ValidationError as e:
            reason = e.errors()[0]["msg"]
            raise InputError(f"{path} line {number}: not a bench record ({reason})") from None
        if record.instance in seen:
            raise InputError(
                f"{path} lines {seen[record.instance]} and {number} record the same instance"
            )
        seen[record.instance] = number
        records.append(record)
    return records


class StoreWriter:
    """The one writer of a store: holds its lock, appends records durably, writes logs."""

    def __init__(self, root: str | Path) -> None:
        self.root = Path(root)
        self._lock: int | None = None

    def __enter__(self) -> StoreWriter:
        (self.root / LOGS).mkdir(parents=True, exist_ok=True)
        self._lock = os.open(self.root / LOCK, os.O_CREAT | os.O_RDWR, 0o644)
        try:
            fcntl.flock(self._lock, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            os.close(self._lock)
            raise InputError(
                f"another bench is writing {self.root}; wait for it or stop it"
            ) from None
        self._cut_unterminated_tail()
        return self

    def __exit__(
        self, kind: type[BaseException] | None, e: BaseException | None, tb: TracebackType | None
    ) -> None:
        if self._lock is not None:
            os.close(self._lock)  # closing releases the flock
            self._lock = None

    def _cut_unterminated_tail(self) -> None:
        path = self.root / RESULTS
        if not path.exists():
            path.touch()
            _fsync_dir(self.root)
            return
        with path.open("rb+") as f:
            data = f.read()
            end = data.rfind(b"\n") + 1
            if end < len(data):
                f.truncate(end)
                os.fsync(f.fileno())

    def drop(self, instances: Iterable[Instance]) -> None:
        """Remove the records of these instances, so that they run again: the file is
        rewritten and swapped in whole, never left half written."""
        gone = set(instances)
        if not gone:
            return
        path = self.root / RESULTS
        kept = [r for r in read_records(self.root) if r.instance not in gone]
        tmp = path.with_name(f".{path.name}.tmp")
        with tmp.open("wb") as f:
            f.write("".join(r.model_dump_json() + "\n" for r in kept).encode())
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, path)
        _fsync_dir(self.root)

    def append(self, record: InstanceRecord) -> None:
        line = (record.model_dump_json() + "\n").encode()
        fd = os.open(self.root / RESULTS, os.O_WRONLY | os.O_APPEND)
        try:
            os.write(fd, line)
            os.fsync(fd)
        finally:
            os.close(fd)

    def write_log(self, instance: Instance, calls: Iterable[CallRecord]) -> str | None:
        """Write the instance's calls, replacing any log an interrupted run left; return the
        path relative to the store, or None when there were no calls."""
        text = "".join(c.model_dump_json() + "\n" for c in calls)
        if not text:
            return None
        relative = f"{LOGS}/{instance.slug}.jsonl"
        target = self.root / relative
        tmp = target.with_name(f".{target.name}.tmp")
        tmp.write_text(text)
        os.replace(tmp, target)  # whole or absent, never half a log
        return relative


def _fsync_dir(path: Path) -> None:
    fd = os.open(path, os.O_RDONLY)
    try:
        os.fsync(fd)
    finally:
        os.close(fd)
