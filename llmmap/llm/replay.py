"""Record every call of a run as JSON Lines, and replay a recording without the model.

A replay answers the n-th request with the n-th recorded answer.  Strict replay (the default)
also demands that the request be the one recorded, so a run that diverges (another prompt,
another attempt) stops with a clear error instead of pairing questions with wrong answers."""

from __future__ import annotations

from collections.abc import Iterable
from pathlib import Path

from pydantic import ValidationError

from llmmap.errors import InputError
from llmmap.llm.base import CallRecord, ChatModel, ChatRequest, Completion, ConstraintKind
from llmmap.llm.errors import ReplayMismatch


def read_records(path: str | Path) -> list[CallRecord]:
    """Load a recording; every way it can be wrong is one InputError naming the line."""
    path = Path(path)
    try:
        lines = path.read_text().splitlines()
    except FileNotFoundError:
        raise InputError(f"replay file not found: {path}") from None
    except OSError as e:
        raise InputError(f"cannot read replay file {path}: {e.strerror}") from None
    records = []
    for number, line in enumerate(lines, 1):
        if not line.strip():
            continue
        try:
            records.append(CallRecord.model_validate_json(line))
        except ValidationError as e:
            first = e.errors()[0]
            where = ".".join(str(p) for p in first["loc"]) or "top level"
            raise InputError(
                f"{path} line {number}: not a call record ({where}: {first['msg']})"
            ) from None
    return records


def write_records(path: str | Path, records: Iterable[CallRecord]) -> None:
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text("".join(r.model_dump_json() + "\n" for r in records))


class RecordingModel:
    """Pass calls through to a model and append each one to a JSON Lines file as it happens,
    so that a run cut short still leaves every call it made."""

    def __init__(self, inner: ChatModel, path: str | Path) -> None:
        self.inner = inner
        self.name = inner.name
        self.constraints = inner.constraints
        self.path = Path(path)
        self.path.parent.mkdir(parents=True, exist_ok=True)
        self.path.write_text("")

    def complete(self, request: ChatRequest) -> Completion:
        completion = self.inner.complete(request)
        record = CallRecord(backend=self.inner.name, request=request, completion=completion)
        with self.path.open("a") as f:
            f.write(record.model_dump_json() + "\n")
        return completion


class ReplayModel:
    """Answer from a recording, in order; `constraints` are those the recording used, so the
    writer builds the same requests it built when the run was recorded."""

    def __init__(self, records: Iterable[CallRecord], strict: bool = True, name: str = "replay"):
        self.records = list(records)
        self.strict = strict
        self.name = name
        self.constraints = frozenset(
            ConstraintKind(r.request.constraint.kind)
            for r in self.records
            if r.request.constraint is not None
        )
        self._next = 0

    @classmethod
    def from_file(cls, path: str | Path, strict: bool = True) -> ReplayModel:
        return cls(read_records(path), strict=strict, name=f"replay:{path}")

    def complete(self, request: ChatRequest) -> Completion:
        n = self._next
        if n >= len(self.records):
            raise ReplayMismatch(
                f"the run asked for call {n + 1} (attempt {request.attempt}) but the recording "
                f"holds only {len(self.records)}"
            )
        record = self.records[n]
        if self.strict and request != record.request:
            raise ReplayMismatch(
                f"the run diverged from the recording at call {n + 1}: "
                + _difference(record.request, request)
            )
        self._next += 1
        return record.completion.model_copy(update={"replayed": True})


def _difference(recorded: ChatRequest, asked: ChatRequest) -> str:
    if recorded.attempt != asked.attempt:
        return f"recorded attempt {recorded.attempt}, asked attempt {asked.attempt}"
    if len(recorded.messages) != len(asked.messages):
        return f"recorded {len(recorded.messages)} messages, asked {len(asked.messages)}"
    for i, (a, b) in enumerate(zip(recorded.messages, asked.messages, strict=True)):
        if a != b:
            return f"message {i + 1} ({b.role}) differs from the recorded one"
    if recorded.constraint != asked.constraint:
        return "the output constraint differs"
    return "max_tokens differs"
