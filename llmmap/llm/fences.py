"""Find the PDDL or JSON in an answer: inside Markdown fences, among prose, after a <think>."""

from __future__ import annotations

import json
import re
from collections.abc import Iterator

from llmmap.llm.errors import LlmAnswerError

_THINK = re.compile(r"<think>.*?(</think>|\Z)", re.DOTALL | re.IGNORECASE)
_FENCE = re.compile(r"```[^\n`]*\n(.*?)(?:```|\Z)", re.DOTALL)
_PREVIEW = 80


def strip_reasoning(text: str) -> str:
    """Drop the <think>...</think> blocks that reasoning models (R1 and its kin) write first."""
    return _THINK.sub("", text)


def _candidates(text: str) -> Iterator[str]:
    """Yield the fenced blocks first, then the whole text: a fence is the model saying 'here'."""
    text = strip_reasoning(text)
    yield from (m.group(1) for m in _FENCE.finditer(text))
    yield text


def preview(text: str) -> str:
    """Return the start of an answer on one line, for error messages."""
    flat = " ".join(text.split())
    return repr(flat[:_PREVIEW] + ("..." if len(flat) > _PREVIEW else ""))


def sexpr_at(text: str, start: int) -> str:
    """Return the parenthesised expression opening at text[start], comments skipped."""
    return _balanced(text, start, "(", ")", strings=False)


def _balanced(text: str, start: int, open_: str, close: str, strings: bool) -> str:
    """Return text[start:] up to the bracket that closes the one at `start`, or to the end.

    An expression cut off before it closes is returned whole, so the parser can say where."""
    depth = 0
    i = start
    in_string = False
    while i < len(text):
        ch = text[i]
        if in_string:
            if ch == "\\":
                i += 1
            elif ch == '"':
                in_string = False
        elif strings and ch == '"':
            in_string = True
        elif not strings and ch == ";":  # a PDDL comment may hold unbalanced parentheses
            newline = text.find("\n", i)
            i = len(text) if newline < 0 else newline
            continue
        elif ch == open_:
            depth += 1
        elif ch == close:
            depth -= 1
            if depth == 0:
                return text[start : i + 1]
        i += 1
    return text[start:]


def _find(text: str, head: str) -> str | None:
    """Return the first parenthesised expression whose head matches the regex `head`."""
    pattern = re.compile(r"\(\s*(?:" + head + r")(?![\w-])", re.IGNORECASE)
    for candidate in _candidates(text):
        match = pattern.search(candidate)
        if match:
            return sexpr_at(candidate, match.start())
    return None


def extract_problem(text: str) -> str:
    """Return the (define (problem ...)) in an answer; raise LlmAnswerError when there is none."""
    found = _find(text, "define")
    if found is None:
        raise LlmAnswerError(
            f"the answer holds no PDDL problem: expected '(define (problem ...) ...)', "
            f"got {preview(text)}"
        )
    return found


def extract_goal(text: str) -> str:
    """Return the goal formula in an answer: inside (:goal ...), an (and ...), or one atom."""
    section = _find(text, ":goal")
    if section is not None:
        inner = section[section.index(":") + len(":goal") :]
        # A closed section ends with its own parenthesis; a cut-off one is left to the parser.
        return inner[:-1] if section.endswith(")") else inner
    found = _find(text, "and") or _find(text, r"[a-z_][\w-]*")
    if found is None:
        raise LlmAnswerError(
            f"the answer holds no PDDL goal: expected '(and (pred a b) ...)', got {preview(text)}"
        )
    return found


def extract_json(text: str) -> object:
    """Return the first JSON object in an answer; raise LlmAnswerError when there is none."""
    for candidate in _candidates(text):
        start = candidate.find("{")
        if start < 0:
            continue
        found = _balanced(candidate, start, "{", "}", strings=True)
        try:
            return json.loads(found)
        except json.JSONDecodeError as e:
            raise LlmAnswerError(
                f"the answer is not valid JSON (line {e.lineno}, column {e.colno}: {e.msg})"
            ) from None
    raise LlmAnswerError(f"the answer holds no JSON object: got {preview(text)}")
