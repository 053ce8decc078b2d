"""The --llm spec: `builtin`, `openai:MODEL`, `local:PATH.gguf` or `replay:FILE`.

Backends are a dict of factories keyed by the spec's prefix, plus a register function, so a
plugin adds one without touching this file.  `builtin` is not a model but the deterministic
translator, which stays the offline default; callers check `is_builtin` first."""

from __future__ import annotations

import os
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Literal

from llmmap.errors import InputError
from llmmap.llm.base import ChatModel, ConstraintKind
from llmmap.llm.local_server import DEFAULT_THREADS
from llmmap.llm.openai_backend import DEFAULT_RETRIES, DEFAULT_TIMEOUT_S
from llmmap.scene.model import Frozen

BUILTIN = "builtin"
BASE_URL_ENV = "LLMMAP_BASE_URL"

Constrain = Literal["auto", "none", "grammar", "json"]


class LlmOptions(Frozen):
    """What the CLI passes to every backend; each takes what it needs."""

    base_url: str | None = None  # None: $LLMMAP_BASE_URL, else the OpenAI API
    timeout_s: float = DEFAULT_TIMEOUT_S
    retries: int = DEFAULT_RETRIES
    threads: int = DEFAULT_THREADS
    constrain: Constrain = "auto"  # auto: a grammar for local models, plain text for servers
    record: Path | None = None  # write every call here as JSON Lines


Factory = Callable[[str, LlmOptions], ChatModel]
_BACKENDS: dict[str, Factory] = {}


def register(prefix: str, factory: Factory) -> None:
    _BACKENDS[prefix] = factory


def backend_names() -> tuple[str, ...]:
    return (BUILTIN, *_BACKENDS)


def is_builtin(spec: str) -> bool:
    return spec == BUILTIN


def parse_spec(spec: str) -> tuple[str, str]:
    """Split `prefix:argument`; raise InputError naming the choices when it is not one."""
    prefix, sep, argument = spec.partition(":")
    if spec == BUILTIN:
        return BUILTIN, ""
    if not sep or prefix not in _BACKENDS or not argument:
        choices = ", ".join([BUILTIN] + [f"{p}:..." for p in _BACKENDS])
        raise InputError(f"unknown --llm {spec!r}; choose one of: {choices}")
    return prefix, argument


def _kinds(constrain: Constrain, auto: frozenset[ConstraintKind]) -> frozenset[ConstraintKind]:
    if constrain == "auto":
        return auto
    return frozenset() if constrain == "none" else frozenset({ConstraintKind(constrain)})


def _openai(model: str, options: LlmOptions) -> ChatModel:
    from llmmap.llm.openai_backend import OpenAIChat

    # Plain text by default: not every server takes a grammar or a strict JSON schema.
    return OpenAIChat(
        model,
        base_url=options.base_url or os.environ.get(BASE_URL_ENV) or None,
        timeout=options.timeout_s,
        retries=options.retries,
        constraints=_kinds(options.constrain, frozenset()),
    )


def _local(path: str, options: LlmOptions) -> ChatModel:
    from llmmap.llm.local_server import LocalModel

    model = LocalModel(path, threads=options.threads, timeout=options.timeout_s)
    model.constraints = _kinds(options.constrain, LocalModel.constraints)
    return model


def _replay(path: str, options: LlmOptions) -> ChatModel:
    from llmmap.llm.replay import ReplayModel

    return ReplayModel.from_file(path)


register("openai", _openai)
register("local", _local)
register("replay", _replay)


@contextmanager
def open_model(spec: str, options: LlmOptions | None = None) -> Iterator[ChatModel]:
    """Yield the backend for a spec, recording its calls if asked; stop local servers after."""
    options = options or LlmOptions()
    prefix, argument = parse_spec(spec)
    if prefix == BUILTIN:
        raise InputError("--llm builtin is the built-in translator, not a model")
    model = _BACKENDS[prefix](argument, options)
    try:
        if options.record is not None:
            from llmmap.llm.replay import RecordingModel

            yield RecordingModel(model, options.record)
        else:
            yield model
    finally:
        close = getattr(model, "close", None)
        if close is not None:
            close()
