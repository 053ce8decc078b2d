"""A fake model for tests: it answers from a queue and keeps every request it was sent."""

from __future__ import annotations

from collections import deque
from collections.abc import Iterable

from llmmap.llm.base import ChatRequest, Completion, ConstraintKind
from llmmap.llm.errors import LlmError


class MockModel:
    """Answer each request with the next queued completion; fail clearly when none is left."""

    def __init__(
        self,
        answers: Iterable[str | Completion] = (),
        constraints: Iterable[ConstraintKind | str] = (),
        name: str = "mock",
    ) -> None:
        self.name = name
        self.constraints = frozenset(ConstraintKind(c) for c in constraints)
        self.requests: list[ChatRequest] = []
        self._queue: deque[Completion] = deque()
        for answer in answers:
            self.enqueue(answer)

    def enqueue(self, answer: str | Completion, finish_reason: str = "stop") -> None:
        if isinstance(answer, str):
            answer = Completion(text=answer, model=self.name, finish_reason=finish_reason)
        self._queue.append(answer)

    def complete(self, request: ChatRequest) -> Completion:
        self.requests.append(request)
        if not self._queue:
            raise LlmError(f"mock model: no answer queued for request {len(self.requests)}")
        return self._queue.popleft()
