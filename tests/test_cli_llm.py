"""`llmmap plan --llm openai:...` against a loopback OpenAI-compatible server, as a user runs it."""

import pytest

from llmmap.cli import main

from .conftest import FIXTURES
from .llm.fake_server import HANG, chat, fake_server

pytest.importorskip("openai")
FENCED_PROBLEM = (FIXTURES / "llm_answer_servewater_seed0.md").read_text()


def test_a_fenced_correct_problem_gives_a_plan_that_validates(tmp_path, monkeypatch):
    monkeypatch.setenv("OPENAI_API_KEY", "sk-test-secret")
    task, plan = tmp_path / "task.json", tmp_path / "plan.json"
    main(["generate", "--task", "servewater", "--seed", "0", "-o", str(task)])
    with fake_server(chat(FENCED_PROBLEM)) as server:
        code = main(
            [
                "plan",
                "--task-file",
                str(task),
                "--llm",
                "openai:fake-model",
                "--base-url",
                server.url,
                "--json",
                str(plan),
            ]
        )
    assert code == 0
    assert main(["validate", str(task), str(plan)]) == 0
    assert "sk-test-secret" not in plan.read_text()


def test_garbage_every_time_stops_after_the_repairs_with_exit_1(tmp_path, capsys):
    with fake_server(chat("Sure! First the left hand grasps the cup.")) as server:
        code = main(
            [
                "plan",
                "--task",
                "servewater",
                "--seed",
                "0",
                "--llm",
                "openai:fake-model",
                "--base-url",
                server.url,
                "--max-repairs",
                "2",
            ]
        )
        requests = server.requests
    assert code == 1
    assert len(requests) == 3  # the first request and two repairs
    for earlier, later in zip(requests, requests[1:], strict=False):
        repair = later["body"]["messages"][-1]["content"]
        assert "the answer holds no PDDL problem" in repair
        assert "Sure! First the left hand grasps the cup." in repair
        assert len(later["body"]["messages"]) > len(earlier["body"]["messages"])
    err = capsys.readouterr().err
    assert err.startswith("llmmap: error:") and len(err.strip().splitlines()) == 1


def test_a_server_that_never_answers_is_abandoned_at_the_llm_timeout(capsys):
    with fake_server(HANG) as server:
        code = main(
            [
                "plan",
                "--task",
                "servefruit",
                "--seed",
                "1",
                "--llm",
                "openai:fake-model",
                "--base-url",
                server.url,
                "--llm-timeout",
                "1",
                "--max-repairs",
                "0",
            ]
        )
    assert code != 0
    assert "llmmap: error:" in capsys.readouterr().err
