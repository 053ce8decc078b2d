"""The errors of talking to a model: each one a single line the CLI can show as it is."""

from __future__ import annotations

from llmmap.errors import LlmmapError


class LlmError(LlmmapError):
    """The model could not be asked, or gave nothing usable."""

    exit_code = 1


class LlmUnavailable(LlmError):
    """No answer at all: connection refused, server gone, package or model file missing."""


class LlmTimeout(LlmError):
    """The server did not answer within the request timeout."""


class LlmRejected(LlmError):
    """The server refused the request: bad key, unknown model, too many retries on 429/5xx."""


class LlmAnswerError(LlmError):
    """An answer that is empty, cut off at max_tokens, or holds no PDDL or JSON.

    Unlike the errors above, this one is about what the model wrote, so the repair loop
    sends it back to the model."""


class ReplayMismatch(LlmError):
    """A replayed run asked for something the recording does not hold."""
