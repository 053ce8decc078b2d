import pytest

from llmmap.errors import InputError
from llmmap.llm.base import ChatRequest, ConstraintKind, user
from llmmap.llm.errors import LlmUnavailable
from llmmap.llm.registry import LlmOptions, backend_names, is_builtin, open_model, parse_spec
from llmmap.llm.replay import read_records
from tests.llm.fake_server import chat, fake_server


def test_specs_split_into_backend_and_argument():
    assert parse_spec("openai:gpt-4o") == ("openai", "gpt-4o")
    assert parse_spec("local:/models/m.gguf") == ("local", "/models/m.gguf")
    assert parse_spec("replay:run.jsonl") == ("replay", "run.jsonl")
    assert is_builtin("builtin")
    assert backend_names()[:4] == ("builtin", "openai", "local", "replay")


@pytest.mark.parametrize("spec", ["gpt-4o", "openai:", "claude:opus", ""])
def test_unknown_specs_name_the_choices(spec):
    with pytest.raises(InputError, match="choose one of: builtin, openai:..., local:"):
        parse_spec(spec)


def test_openai_takes_the_base_url_from_the_environment(monkeypatch):
    pytest.importorskip("openai")
    with fake_server(chat("hello")) as server:
        monkeypatch.setenv("LLMMAP_BASE_URL", server.url)
        with open_model("openai:served-model") as model:
            assert model.constraints == frozenset()  # plain text unless asked
            assert model.complete(ChatRequest(messages=(user("hi"),))).text == "hello"
    assert server.requests[0]["body"]["model"] == "served-model"


def test_constrain_picks_what_the_backend_enforces(monkeypatch):
    pytest.importorskip("openai")
    monkeypatch.setenv("LLMMAP_BASE_URL", "http://127.0.0.1:9/v1")
    with open_model("openai:m", LlmOptions(constrain="json")) as model:
        assert model.constraints == {ConstraintKind.JSON}
    with open_model("local:/nowhere/m.gguf") as model:
        assert model.constraints == {ConstraintKind.GRAMMAR, ConstraintKind.JSON}
    with open_model("local:/nowhere/m.gguf", LlmOptions(constrain="none")) as model:
        assert model.constraints == frozenset()


def test_a_missing_model_file_is_a_clear_error():
    with (
        open_model("local:/nowhere/m.gguf") as model,
        pytest.raises(LlmUnavailable, match="model file not found: /nowhere/m.gguf"),
    ):
        model.complete(ChatRequest(messages=(user("hi"),)))


def test_recording_wraps_any_backend(tmp_path, monkeypatch):
    pytest.importorskip("openai")
    path = tmp_path / "calls.jsonl"
    with fake_server(chat("hello")) as server:
        options = LlmOptions(base_url=server.url, record=path)
        with open_model("openai:m", options) as model:
            model.complete(ChatRequest(messages=(user("hi"),)))
    (record,) = read_records(path)
    assert record.backend == "openai:m" and record.completion.text == "hello"
