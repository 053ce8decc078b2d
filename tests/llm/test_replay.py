import pytest

from llmmap.errors import InputError
from llmmap.llm.base import ChatRequest, Constraint, ConstraintKind, user
from llmmap.llm.errors import ReplayMismatch
from llmmap.llm.mock import MockModel
from llmmap.llm.replay import RecordingModel, ReplayModel, read_records

FIRST = ChatRequest(messages=(user("one"),), attempt=1)
SECOND = ChatRequest(
    messages=(user("two"),),
    attempt=2,
    constraint=Constraint(kind=ConstraintKind.GRAMMAR, spec="root ::= x"),
)


def record(tmp_path):
    path = tmp_path / "calls.jsonl"
    recorder = RecordingModel(MockModel(["a", "b"], name="mock:x"), path)
    answers = [recorder.complete(FIRST).text, recorder.complete(SECOND).text]
    return path, answers


def test_a_recording_replays_the_same_answers_offline(tmp_path):
    path, answers = record(tmp_path)
    replay = ReplayModel.from_file(path)
    assert replay.constraints == {ConstraintKind.GRAMMAR}
    replayed = [replay.complete(FIRST), replay.complete(SECOND)]
    assert [c.text for c in replayed] == answers
    assert all(c.replayed for c in replayed)
    records = read_records(path)
    assert [r.request.attempt for r in records] == [1, 2]
    assert records[0].backend == "mock:x"


def test_a_run_that_diverges_stops_with_a_clear_error(tmp_path):
    path, _ = record(tmp_path)
    replay = ReplayModel.from_file(path)
    with pytest.raises(ReplayMismatch, match="diverged .* call 1: message 1 \\(user\\) differs"):
        replay.complete(ChatRequest(messages=(user("something else"),)))
    with pytest.raises(ReplayMismatch, match="recorded attempt 1, asked attempt 3"):
        replay.complete(FIRST.model_copy(update={"attempt": 3}))


def test_asking_more_than_was_recorded_is_a_clear_error(tmp_path):
    path, _ = record(tmp_path)
    replay = ReplayModel.from_file(path)
    replay.complete(FIRST)
    replay.complete(SECOND)
    with pytest.raises(ReplayMismatch, match="call 3 .* holds only 2"):
        replay.complete(FIRST)


def test_loose_replay_ignores_the_prompt(tmp_path):
    path, answers = record(tmp_path)
    replay = ReplayModel.from_file(path, strict=False)
    assert replay.complete(ChatRequest(messages=(user("changed"),))).text == answers[0]


def test_bad_recordings_are_input_errors(tmp_path):
    with pytest.raises(InputError, match="replay file not found"):
        read_records(tmp_path / "missing.jsonl")
    bad = tmp_path / "bad.jsonl"
    bad.write_text('{"format": "llmmap.llm-call/1"}\n')
    with pytest.raises(InputError, match="line 1: not a call record"):
        read_records(bad)
