"""The one interface every backend implements, and the records every call leaves behind."""

from __future__ import annotations

from enum import StrEnum
from typing import Literal, Protocol

from pydantic import Field

from llmmap.scene.model import Frozen

CALL_FORMAT = "llmmap.llm-call/1"
DEFAULT_MAX_TOKENS = 1024


class Message(Frozen):
    role: Literal["system", "user", "assistant"]
    content: str


class ConstraintKind(StrEnum):
    GRAMMAR = "grammar"  # a llama.cpp GBNF grammar, sent as extra_body["grammar"]
    JSON = "json"  # a JSON schema, sent as OpenAI structured outputs (response_format)


class Constraint(Frozen):
    """What the answer must look like; `spec` is GBNF text or a JSON schema as JSON text.

    Text, not a dict, so that a request stays hashable and replays byte for byte."""

    kind: ConstraintKind
    spec: str


class ChatRequest(Frozen):
    """One call: the conversation so far, how to constrain the answer, and which attempt it is."""

    messages: tuple[Message, ...]
    constraint: Constraint | None = None
    max_tokens: int = DEFAULT_MAX_TOKENS
    attempt: int = Field(default=1, ge=1)  # not sent; kept so records and replays line up


class Completion(Frozen):
    """The model's answer and what it cost."""

    text: str
    model: str
    finish_reason: str | None = None  # "stop", or "length" when cut off at max_tokens
    prompt_tokens: int | None = None
    completion_tokens: int | None = None
    latency_s: float = 0.0
    replayed: bool = False


class CallRecord(Frozen):
    """A request with its answer: one line of a recording, enough to replay the call."""

    format: Literal["llmmap.llm-call/1"] = CALL_FORMAT
    backend: str
    request: ChatRequest
    completion: Completion


class ChatModel(Protocol):
    """A backend: `name` is its --llm spec, `constraints` the kinds it can enforce."""

    name: str
    constraints: frozenset[ConstraintKind]

    def complete(self, request: ChatRequest) -> Completion:
        """Return the model's answer, or raise an LlmError subclass."""
        ...


def system(text: str) -> Message:
    return Message(role="system", content=text)


def user(text: str) -> Message:
    return Message(role="user", content=text)


def assistant(text: str) -> Message:
    return Message(role="assistant", content=text)
