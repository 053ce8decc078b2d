"""The store: durable appends, an interrupted tail skipped and cut, clear errors otherwise."""

import json

import pytest

from llmmap.errors import InputError
from llmmap.evaluate.store import RESULTS, InstanceRecord, StoreWriter, read_records
from llmmap.llm.base import CallRecord, ChatRequest, Completion, user

from .records import record


def test_records_come_back_as_written(tmp_path):
    written = [record("llm+map", seed=s) for s in range(3)]
    with StoreWriter(tmp_path) as store:
        for r in written:
            store.append(r)
    assert read_records(tmp_path) == written


def test_an_unterminated_tail_is_skipped_then_cut_by_the_next_writer(tmp_path):
    with StoreWriter(tmp_path) as store:
        store.append(record("llm+map", seed=0))
    whole = record("llm+map", seed=1).model_dump_json()
    with (tmp_path / RESULTS).open("a") as f:
        f.write(whole[: len(whole) // 2])  # killed in the middle of a write
    assert [r.seed for r in read_records(tmp_path)] == [0]
    with StoreWriter(tmp_path) as store:
        store.append(record("llm+map", seed=1))
    assert [r.seed for r in read_records(tmp_path)] == [0, 1]
    assert (tmp_path / RESULTS).read_text().count("\n") == 2


def test_a_bad_line_in_the_middle_is_an_error_naming_it(tmp_path):
    lines = [record("llm+map", seed=0).model_dump_json(), "{not json", ""]
    (tmp_path / RESULTS).write_text("\n".join(lines))
    with pytest.raises(InputError, match="line 2: not a bench record"):
        read_records(tmp_path)


def test_two_records_of_one_instance_are_an_error(tmp_path):
    line = record("llm+map").model_dump_json()
    (tmp_path / RESULTS).write_text(f"{line}\n{line}\n")
    with pytest.raises(InputError, match="lines 1 and 2 record the same instance"):
        read_records(tmp_path)


def test_a_missing_store_is_an_error(tmp_path):
    with pytest.raises(InputError, match="no bench results"):
        read_records(tmp_path / "nowhere")


def test_a_second_writer_is_refused(tmp_path):
    with StoreWriter(tmp_path), pytest.raises(InputError, match="another bench is writing"):
        StoreWriter(tmp_path).__enter__()
    with StoreWriter(tmp_path):  # released when the first one closed
        pass


def test_logs_hold_the_calls_as_json_lines(tmp_path):
    call = CallRecord(
        backend="openai:m",
        request=ChatRequest(messages=(user("hi"),)),
        completion=Completion(text="hello", model="m", prompt_tokens=3),
    )
    r = record("llm+map", model="openai:m")
    with StoreWriter(tmp_path) as store:
        assert store.write_log(r.instance, []) is None
        path = store.write_log(r.instance, [call, call])
    assert path.startswith("logs/") and path.endswith(".jsonl")
    lines = (tmp_path / path).read_text().splitlines()
    assert [CallRecord.model_validate_json(line) for line in lines] == [call, call]


def test_a_record_is_one_json_object_with_its_format(tmp_path):
    data = json.loads(record("llm+p").model_dump_json())
    assert data["format"] == "llmmap.bench-record/1"
    assert InstanceRecord.model_validate(data).instance.method == "llm+p"
