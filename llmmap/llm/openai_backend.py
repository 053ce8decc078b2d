"""Any OpenAI-compatible server through the official client: OpenAI, DeepSeek, vLLM, Ollama,
llama.cpp.  One code path; the server's quirks are options, not subclasses."""

from __future__ import annotations

import contextlib
import json
import logging
import os
import time
from collections.abc import Callable, Iterable
from typing import Any

from pydantic import ValidationError

from llmmap.llm.base import ChatRequest, Completion, ConstraintKind
from llmmap.llm.errors import LlmError, LlmRejected, LlmTimeout, LlmUnavailable

log = logging.getLogger(__name__)

API_KEY_ENV = "OPENAI_API_KEY"
DEFAULT_TIMEOUT_S = 300.0  # reasoning models (o1, R1) took up to ~220 s a call in the paper
DEFAULT_RETRIES = 3
BACKOFF_S = 1.0
BACKOFF_CAP_S = 20.0
# Local servers ignore the key, but the client insists on one.
NO_KEY = "no-key"
# OpenAI's reasoning models take max_completion_tokens and no temperature.
_REASONING_PREFIXES = ("o1", "o3", "o4", "gpt-5")


def _retryable(status: int) -> bool:
    return status == 429 or status >= 500


class OpenAIChat:
    """A chat model behind an OpenAI-compatible HTTP API.

    Every request has a timeout; 429 and 5xx answers are retried with exponential backoff,
    each wait capped (Retry-After is honoured up to the cap), at most `retries` times. A
    timeout is not retried: a hung server is abandoned at `timeout` seconds."""

    def __init__(
        self,
        model: str,
        *,
        base_url: str | None = None,
        api_key: str | None = None,
        timeout: float = DEFAULT_TIMEOUT_S,
        retries: int = DEFAULT_RETRIES,
        backoff_s: float = BACKOFF_S,
        backoff_cap_s: float = BACKOFF_CAP_S,
        constraints: Iterable[ConstraintKind] = (),
        name: str | None = None,
        sleep: Callable[[float], None] = time.sleep,
    ) -> None:
        try:
            import openai
        except ImportError:
            raise LlmUnavailable(
                "the openai package is not installed: pip install 'llmmap[llm]'"
            ) from None
        key = api_key or os.environ.get(API_KEY_ENV)
        if not key and base_url is None:
            raise LlmUnavailable(f"set {API_KEY_ENV} to use the OpenAI API, or give --base-url")
        self.name = name or f"openai:{model}"
        self.model = model
        self.constraints = frozenset(constraints)
        self.where = base_url or "the OpenAI API"
        self._key = key or NO_KEY
        self._timeout = timeout
        self._retries = retries
        self._backoff = (backoff_s, backoff_cap_s)
        self._sleep = sleep
        self._openai = openai
        # The client's own retries are off: ours are capped and tested.
        self._client = openai.OpenAI(
            api_key=self._key, base_url=base_url, timeout=timeout, max_retries=0
        )

    def complete(self, request: ChatRequest) -> Completion:
        kwargs = self._arguments(request)
        start = time.perf_counter()
        for retry in range(self._retries + 1):
            try:
                response = self._client.chat.completions.create(**kwargs)
            except self._openai.APITimeoutError:
                raise LlmTimeout(
                    f"{self.where} did not answer within {self._timeout:g} s (--llm-timeout)"
                ) from None
            except self._openai.APIConnectionError as e:
                raise LlmUnavailable(f"cannot reach {self.where}: {self._reason(e)}") from None
            except self._openai.APIStatusError as e:
                if _retryable(e.status_code) and retry < self._retries:
                    delay = self._delay(retry, e)
                    log.warning("%s: HTTP %s, retrying in %.1f s", self.where, e.status_code, delay)
                    self._sleep(delay)
                    continue
                tries = f" after {retry + 1} tries" if retry else ""
                raise LlmRejected(
                    f"{self.where} answered HTTP {e.status_code}{tries}: {self._message(e)}"
                ) from None
            except self._openai.OpenAIError as e:  # e.g. a body that is not a chat completion
                raise LlmError(
                    f"{self.where} gave an unreadable answer: {self._redact(e)}"
                ) from None
            return self._completion(response, time.perf_counter() - start)
        raise AssertionError("unreachable: the last retry returns or raises")

    def close(self) -> None:
        self._client.close()

    def _arguments(self, request: ChatRequest) -> dict[str, Any]:
        kwargs: dict[str, Any] = {
            "model": self.model,
            "messages": [m.model_dump() for m in request.messages],
        }
        if self.model.startswith(_REASONING_PREFIXES):
            kwargs["max_completion_tokens"] = request.max_tokens
        else:
            kwargs["max_tokens"] = request.max_tokens
            kwargs["temperature"] = 0.0  # the same prompt should give the same problem
        constraint = request.constraint
        if constraint is not None and constraint.kind == ConstraintKind.GRAMMAR:
            kwargs["extra_body"] = {"grammar": constraint.spec}
        elif constraint is not None and constraint.kind == ConstraintKind.JSON:
            kwargs["response_format"] = {
                "type": "json_schema",
                "json_schema": {
                    "name": "answer",
                    "schema": json.loads(constraint.spec),
                    "strict": True,
                },
            }
        return kwargs

    def _completion(self, response: Any, latency: float) -> Completion:
        """Read the answer; a body of the wrong shape is a clear error, not a traceback."""
        try:
            choice = response.choices[0] if response.choices else None
            usage = response.usage
            return Completion(
                text=(choice.message.content or "") if choice and choice.message else "",
                model=response.model or self.model,
                finish_reason=choice.finish_reason if choice else None,
                prompt_tokens=getattr(usage, "prompt_tokens", None),
                completion_tokens=getattr(usage, "completion_tokens", None),
                latency_s=latency,
            )
        except (AttributeError, TypeError, ValidationError):
            raise LlmError(f"{self.where} gave an answer that is not a chat completion") from None

    def _delay(self, retry: int, error: Any) -> float:
        base, cap = self._backoff
        delay = base * 2**retry
        # No header, or a date instead of seconds: keep the exponential delay.
        with contextlib.suppress(AttributeError, TypeError, ValueError):
            delay = max(delay, float(error.response.headers.get("retry-after", 0)))
        return min(delay, cap)

    def _message(self, error: Any) -> str:
        body = getattr(error, "body", None)
        if isinstance(body, dict):
            inner = body.get("error", body)
            text = inner.get("message") if isinstance(inner, dict) else inner
        else:
            text = body or getattr(error, "message", "")
        return self._redact(" ".join(str(text).split())[:200])

    def _reason(self, error: BaseException) -> str:
        """Return the innermost cause, which says what went wrong (e.g. connection refused)."""
        while (inner := error.__cause__ or error.__context__) is not None:
            error = inner
        return self._redact(str(error) or type(error).__name__)

    def _redact(self, text: object) -> str:
        """Keep the key out of every message, whatever a server chose to echo back."""
        out = str(text)
        return out.replace(self._key, "***") if self._key != NO_KEY else out
