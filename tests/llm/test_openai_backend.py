import json
import logging
import time

import pytest

pytest.importorskip("openai")

from llmmap.llm.base import CallRecord, ChatRequest, Constraint, ConstraintKind, user  # noqa: E402
from llmmap.llm.errors import (  # noqa: E402
    LlmError,
    LlmRejected,
    LlmTimeout,
    LlmUnavailable,
)
from llmmap.llm.openai_backend import OpenAIChat  # noqa: E402
from tests.llm.fake_server import HANG, Reply, chat, error, fake_server, refused_url  # noqa: E402

SECRET = "sk-test-0123456789-never-print-me"
REQUEST = ChatRequest(messages=(user("write a goal"),), max_tokens=64)


@pytest.fixture(autouse=True)
def api_key(monkeypatch):
    monkeypatch.setenv("OPENAI_API_KEY", SECRET)


def model(url: str, **kw) -> OpenAIChat:
    kw.setdefault("timeout", 5.0)
    kw.setdefault("backoff_s", 0.01)
    return OpenAIChat("fake-model", base_url=url, **kw)


def test_answer_tokens_and_model_are_reported():
    with fake_server(chat("(and (on a b))")) as server:
        completion = model(server.url).complete(REQUEST)
    assert completion.text == "(and (on a b))"
    assert (completion.prompt_tokens, completion.completion_tokens) == (11, 7)
    assert completion.model == "fake-model"
    assert completion.finish_reason == "stop"
    assert completion.latency_s > 0
    body = server.requests[0]["body"]
    assert body["messages"] == [{"role": "user", "content": "write a goal"}]
    assert body["max_tokens"] == 64 and body["temperature"] == 0


def test_grammar_and_schema_travel_in_the_request():
    grammar = Constraint(kind=ConstraintKind.GRAMMAR, spec='root ::= "(and)"')
    schema = Constraint(kind=ConstraintKind.JSON, spec=json.dumps({"type": "object"}))
    with fake_server(chat("x")) as server:
        m = model(server.url)
        m.complete(REQUEST.model_copy(update={"constraint": grammar}))
        m.complete(REQUEST.model_copy(update={"constraint": schema}))
    assert server.requests[0]["body"]["grammar"] == 'root ::= "(and)"'
    fmt = server.requests[1]["body"]["response_format"]
    assert fmt["type"] == "json_schema"
    assert fmt["json_schema"]["schema"] == {"type": "object"}


def test_reasoning_models_get_max_completion_tokens_and_no_temperature():
    with fake_server(chat("x")) as server:
        OpenAIChat("o1", base_url=server.url).complete(REQUEST)
    body = server.requests[0]["body"]
    assert body["max_completion_tokens"] == 64
    assert "max_tokens" not in body and "temperature" not in body


def test_hung_server_is_abandoned_at_the_timeout():
    with fake_server(HANG) as server:
        start = time.monotonic()
        with pytest.raises(LlmTimeout, match="did not answer within 0.5 s"):
            model(server.url, timeout=0.5).complete(REQUEST)
        elapsed = time.monotonic() - start
    assert elapsed < 2.5
    assert len(server.requests) == 1  # a timeout is not retried


def test_refused_connection_is_a_clear_error():
    with pytest.raises(LlmUnavailable, match="cannot reach http://127.0.0.1"):
        model(refused_url()).complete(REQUEST)


def test_a_500_then_a_good_answer_succeeds():
    with fake_server(error(500), chat("(and (on a b))")) as server:
        completion = model(server.url).complete(REQUEST)
    assert completion.text == "(and (on a b))"
    assert len(server.requests) == 2


def test_429_backoff_is_capped_and_gives_up():
    # Retry-After asks for 100 s; the cap holds every wait to 0.2 s.
    with fake_server(error(429, "slow down", retry_after="100")) as server:
        start = time.monotonic()
        with pytest.raises(LlmRejected, match="HTTP 429 after 4 tries: slow down"):
            model(server.url, retries=3, backoff_cap_s=0.2).complete(REQUEST)
        elapsed = time.monotonic() - start
    assert len(server.requests) == 4
    assert elapsed < 2.0


def test_backoff_grows_exponentially_up_to_the_cap():
    waits: list[float] = []
    with fake_server(error(503)) as server:
        m = model(server.url, retries=4, backoff_s=1.0, backoff_cap_s=3.0, sleep=waits.append)
        with pytest.raises(LlmRejected):
            m.complete(REQUEST)
    assert waits == [1.0, 2.0, 3.0, 3.0]


def test_client_errors_are_not_retried():
    with (
        fake_server(error(400, "unknown model")) as server,
        pytest.raises(LlmRejected, match="HTTP 400: unknown model"),
    ):
        model(server.url).complete(REQUEST)
    assert len(server.requests) == 1


def test_a_body_that_is_not_a_completion_is_a_clear_error():
    html = Reply(body=b"<html>hello</html>", content_type="text/html")
    with fake_server(html) as server, pytest.raises(LlmError, match="not a chat completion"):
        model(server.url).complete(REQUEST)


@pytest.mark.parametrize(
    "body",
    [b'{"choices": [{"message": {"content": 5}}]}', b'{"choices": ["x"]}', b"[1, 2]"],
)
def test_a_completion_of_the_wrong_shape_is_a_clear_error(body):
    with fake_server(Reply(body=body)) as server, pytest.raises(LlmError, match="not a chat"):
        model(server.url).complete(REQUEST)


def test_empty_and_cut_off_answers_come_back_as_they_are():
    # The writer decides what an empty or cut-off answer means; the backend reports it.
    with fake_server(chat(None), chat("(and (on a", finish_reason="length")) as server:
        m = model(server.url)
        assert m.complete(REQUEST).text == ""
        assert m.complete(REQUEST).finish_reason == "length"


def test_the_api_key_is_sent_but_never_recorded_logged_or_shown(caplog):
    echo = f"bad key {SECRET}"  # a server that echoes the key back in its errors
    with fake_server(error(500, echo), chat("ok"), error(401, echo)) as server:
        m = model(server.url)
        with caplog.at_level(logging.DEBUG):
            record = CallRecord(backend=m.name, request=REQUEST, completion=m.complete(REQUEST))
            with pytest.raises(LlmRejected) as failure:
                m.complete(REQUEST)
    assert server.requests[0]["headers"]["authorization"] == f"Bearer {SECRET}"
    assert "HTTP 401" in str(failure.value)
    for text in (record.model_dump_json(), str(failure.value), caplog.text, m.name, m.where):
        assert SECRET not in text


def test_the_openai_api_needs_a_key(monkeypatch):
    monkeypatch.delenv("OPENAI_API_KEY")
    with pytest.raises(LlmUnavailable, match="set OPENAI_API_KEY"):
        OpenAIChat("gpt-4o")


def test_a_local_server_needs_no_key(monkeypatch):
    monkeypatch.delenv("OPENAI_API_KEY")
    with fake_server(chat("ok")) as server:
        assert model(server.url).complete(REQUEST).text == "ok"
