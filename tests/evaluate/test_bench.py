"""The bench: instances, recorded failures, a model through a loopback server, resume."""

import json
import os
import signal
import subprocess
import sys
import time
from collections import Counter
from contextlib import closing
from pathlib import Path

import pytest

import llmmap
from llmmap.cli import main
from llmmap.errors import InputError, Unsolvable
from llmmap.evaluate import bench as bench_module
from llmmap.evaluate.bench import Job, Settings, bench, instances, run_instance
from llmmap.evaluate.executors import InlineExecutor, ProcessExecutor, RayExecutor, make_executor
from llmmap.evaluate.store import RESULTS, Instance, StoreWriter, read_records
from llmmap.llm.base import CallRecord
from llmmap.llm.registry import LlmOptions
from tests.conftest import FIXTURES

SETTINGS = Settings()
OPTIONS = LlmOptions()


def job(method="llm+map", model="builtin", family="servewater", seed=0) -> Job:
    instance = Instance(method=method, model=model, family=family, seed=seed)
    return Job(instance=instance, settings=SETTINGS, llm=OPTIONS)


def test_instances_go_seed_by_seed_and_skip_direct_with_builtin():
    found = instances(["llm+map", "llm-direct"], ["builtin", "openai:m"], ["servewater"], 2)
    assert [(i.seed, i.method, i.model) for i in found] == [
        (0, "llm+map", "builtin"),
        (0, "llm+map", "openai:m"),
        (0, "llm-direct", "openai:m"),
        (1, "llm+map", "builtin"),
        (1, "llm+map", "openai:m"),
        (1, "llm-direct", "openai:m"),
    ]
    with pytest.raises(InputError, match="unknown family 'servetea'"):
        instances(["llm+map"], ["builtin"], ["servetea"], 1)
    with pytest.raises(InputError, match="unknown method"):
        instances(["llm+x"], ["builtin"], ["servewater"], 1)


def test_a_planner_error_is_a_failed_record_with_its_reason(monkeypatch):
    def unsolvable(*args, **kwargs):
        raise Unsolvable("no plan exists")

    monkeypatch.setattr(bench_module, "plan_task", unsolvable)
    record = run_instance(job()).record
    assert (record.success, record.failure_kind, record.failure) == (
        False,
        "Unsolvable",
        "no plan exists",
    )
    assert record.llm_s == 0.0 and record.planner_s == pytest.approx(record.total_s)
    assert record.planner == "optimal" and record.steps is None


def test_an_unexpected_exception_is_recorded_as_a_crash(monkeypatch):
    def broken(*args):
        raise KeyError("spot")

    monkeypatch.setattr(bench_module, "generate", broken)
    record = run_instance(job(method="llm+p")).record
    assert (record.failure_kind, record.failure) == ("crash/KeyError", "'spot'")
    assert record.llm_s is None and record.planner_s is None and record.planner == "sequential"


def test_a_model_through_a_loopback_server_leaves_tokens_and_a_log(tmp_path):
    pytest.importorskip("openai")
    from tests.llm.fake_server import chat, fake_server

    answer = (FIXTURES / "llm_answer_servewater_seed0.md").read_text()
    todo = instances(["llm+map", "llm-direct"], ["openai:fake"], ["servewater"], 1)
    with fake_server(chat(answer)) as server:
        options = LlmOptions(base_url=server.url, retries=0)
        bench(tmp_path, todo, SETTINGS, options, InlineExecutor())
    by_method = {r.method: r for r in read_records(tmp_path)}
    planned, direct = by_method["llm+map"], by_method["llm-direct"]
    assert planned.success and planned.attempts == 1 and planned.steps >= 1
    assert (planned.prompt_tokens, planned.completion_tokens) == (11, 7)
    log = (tmp_path / planned.log).read_text().splitlines()
    assert CallRecord.model_validate_json(log[0]).completion.text == answer
    # A PDDL answer is no JSON plan: the direct baseline fails, with its call logged.
    assert not direct.success and direct.failure_kind.startswith("RepairFailed/")
    assert direct.planner is None and (tmp_path / direct.log).exists()


def test_a_store_is_resumed_only_with_resume_and_the_same_settings(tmp_path):
    todo = instances(["llm+map"], ["builtin"], ["servewater"], 1)
    assert bench(tmp_path, todo, SETTINGS, OPTIONS, InlineExecutor()).ran == 1
    with pytest.raises(InputError, match="already holds 1 results; pass --resume"):
        bench(tmp_path, todo, SETTINGS, OPTIONS, InlineExecutor())
    other = Settings(timeout_s=5.0)
    with pytest.raises(InputError, match="other settings .*timeout_s 60.0 → 5.0"):
        bench(tmp_path, todo, other, OPTIONS, InlineExecutor(), resume=True)
    again = bench(tmp_path, todo, SETTINGS, OPTIONS, InlineExecutor(), resume=True)
    assert (again.ran, again.skipped) == (0, 1)


def test_a_store_made_before_the_parallel_option_resumes_only_under_free(tmp_path):
    todo = instances(["llm+map"], ["builtin"], ["stackblock-4"], 1)
    free = Settings(parallel="free")
    assert bench(tmp_path, todo, free, OPTIONS, InlineExecutor()).ran == 1
    manifest = tmp_path / bench_module.MANIFEST
    data = json.loads(manifest.read_text())
    del data["settings"]["parallel"]  # as a store written before the option existed
    manifest.write_text(json.dumps(data))
    with pytest.raises(InputError, match="parallel 'free' → 'safe'"):
        bench(tmp_path, todo, SETTINGS, OPTIONS, InlineExecutor(), resume=True)
    assert bench(tmp_path, todo, free, OPTIONS, InlineExecutor(), resume=True).skipped == 1


def test_the_bench_plans_and_judges_under_the_rule_it_was_given():
    safe = run_instance(job(family="stackblock-5")).record
    free = run_instance(
        Job(
            instance=job(family="stackblock-5").instance,
            settings=Settings(parallel="free"),
            llm=OPTIONS,
        )
    ).record
    assert SETTINGS.parallel == "safe" and safe.success and free.success
    assert (safe.steps, free.steps) == (12, 11)  # seed 0: safety costs one step


def bench_command(out, *extra) -> list[str]:
    return [
        sys.executable,
        "-m",
        "llmmap.cli",
        "bench",
        "--families",
        "servewater,servefruit",
        "--runs",
        "3",
        "--methods",
        "llm+map,llm+p",
        "--out",
        str(out),
        *extra,
    ]


def test_a_bench_killed_midway_resumes_to_exactly_one_record_per_instance(tmp_path):
    out = tmp_path / "store"
    process = subprocess.Popen(
        bench_command(out, "-j", "2"), stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL
    )
    results = out / RESULTS
    deadline = time.monotonic() + 120
    while time.monotonic() < deadline and process.poll() is None:
        if results.exists() and results.read_text().count("\n") >= 3:
            break
        time.sleep(0.05)
    process.send_signal(signal.SIGKILL)
    process.wait()
    before = len(read_records(out))
    assert 3 <= before < 12, "the bench should have been killed midway"
    with results.open("a") as f:
        f.write('{"format": "llmmap.bench-rec')  # as if killed in the middle of a write
    rerun = subprocess.run(
        bench_command(out, "--resume"), capture_output=True, text=True, timeout=300
    )
    assert rerun.returncode == 0, rerun.stderr
    assert f"{12 - before} instances run, {before} already in the store" in rerun.stdout
    counts = Counter(r.instance for r in read_records(out))
    assert len(counts) == 12 and set(counts.values()) == {1}


def square(n: int) -> int:
    return n * n


def test_the_process_pool_returns_every_result():
    assert sorted(ProcessExecutor(2).map(square, range(6))) == [0, 1, 4, 9, 16, 25]
    assert isinstance(make_executor("local", 1), InlineExecutor)
    with pytest.raises(InputError, match="-j must be at least 1"):
        make_executor("local", 0)


class FakeRay:
    """Just enough of ray's task API to drive RayExecutor: tasks run when their result is
    fetched, so the number in flight can be watched."""

    def __init__(self) -> None:
        self.in_flight: list[tuple] = []
        self.most_in_flight = 0
        self.cancelled: list[tuple] = []
        self.address = "unset"

    def init(self, address=None, **options) -> None:
        self.address, self.options = address, options

    def remote(self, fn):
        ray = self

        class Remote:
            def remote(self, job):
                ref = (fn, job)
                ray.in_flight.append(ref)
                ray.most_in_flight = max(ray.most_in_flight, len(ray.in_flight))
                return ref

        return Remote()

    def wait(self, refs, num_returns=1):
        return refs[:num_returns], refs[num_returns:]

    def get(self, ref):
        self.in_flight.remove(ref)
        fn, job = ref
        return fn(job)

    def cancel(self, ref, force=False) -> None:
        self.cancelled.append(ref)


def test_the_ray_executor_keeps_at_most_j_in_flight_and_cancels_on_close(monkeypatch):
    fake = FakeRay()
    monkeypatch.setitem(sys.modules, "ray", fake)
    executor = RayExecutor(3, address="local")  # "local": no cluster to check for first
    assert sorted(executor.map(square, range(7))) == [0, 1, 4, 9, 16, 25, 36]
    assert fake.most_in_flight == 3 and fake.address == "local"
    # The driver's llmmap goes to the workers (tests/evaluate/test_ray_executor.py runs it).
    assert fake.options["runtime_env"]["py_modules"] == [str(Path(llmmap.__file__).parent)]
    with closing(executor.map(square, range(7))) as results:
        next(results)
    assert len(fake.cancelled) == 2  # the two still in flight when the caller stopped


def test_ray_missing_is_a_clear_error_naming_the_extra(monkeypatch):
    monkeypatch.setitem(sys.modules, "ray", None)  # import ray now raises ImportError
    with pytest.raises(InputError, match=r"pip install 'llmmap\[ray\]'"):
        make_executor("ray", 2)


@pytest.mark.parametrize(
    "args, message",
    [
        (["--methods", "llm-direct"], "nothing to run"),
        (["--llm", "claude:opus"], "unknown --llm 'claude:opus'"),
        (["--planner", "nope"], "unknown planner 'nope'"),
        (["--executor", "ray"], "pip install 'llmmap[ray]'"),
        (["--runs", "0"], "--runs must be at least 1"),
    ],
)
def test_bad_bench_arguments_are_one_line_errors(tmp_path, capsys, monkeypatch, args, message):
    monkeypatch.setitem(sys.modules, "ray", None)
    assert main(["bench", "--out", str(tmp_path), *args]) == 2
    err = capsys.readouterr().err
    assert message in err and err.count("llmmap: error:") == 1
    assert not os.path.exists(tmp_path / RESULTS)


def test_retry_failed_runs_again_the_failures_of_the_kinds_asked_and_replaces_their_records(
    tmp_path,
):
    todo = instances(["llm+map"], ["builtin"], ["servewater"], 2)
    assert bench(tmp_path, todo[:1], SETTINGS, OPTIONS, InlineExecutor()).ran == 1
    # As if the second instance had failed on a server that went down.
    down = run_instance(job(seed=1)).record.model_copy(
        update={
            "success": False,
            "failure_kind": "RepairFailed/llm",
            "failure": "attempt 1: timed out",
        }
    )
    with StoreWriter(tmp_path) as store:
        store.append(down)

    retry = ["RepairFailed/pddl", "crash"]
    other_kind = bench(tmp_path, todo, SETTINGS, OPTIONS, InlineExecutor(), True, retry=retry)
    assert (other_kind.ran, other_kind.retried) == (0, 0)

    again = bench(
        tmp_path, todo, SETTINGS, OPTIONS, InlineExecutor(), resume=True, retry=["RepairFailed/llm"]
    )
    assert (again.ran, again.retried, again.skipped) == (1, 1, 1)
    records = read_records(tmp_path)
    assert len(records) == 2 and all(r.success for r in records)


def test_retry_failed_needs_resume(tmp_path, capsys):
    code = main(["bench", "--families", "servewater", "--out", str(tmp_path), "--retry-failed"])
    assert code == 2
    assert "pass --resume too" in capsys.readouterr().err


def test_the_mixed_families_bench_and_report(tmp_path):
    out = tmp_path / "mixed"
    code = main(["bench", "--families", "stack-and-serve", "--runs", "1", "--out", str(out)])
    assert code == 0
    records = read_records(out)
    assert records and all(r.family == "stack-and-serve" and r.success for r in records)
    assert main(["report", str(out), "-o", str(out / "report")]) == 0
    assert "StackAndServe" in (out / "report" / "report.md").read_text()
