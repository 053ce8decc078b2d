"""The command line as a user meets it: outputs, exit codes, one-line errors."""

import json
import os
import signal
import subprocess
import sys
import time

import pytest

from llmmap.cli import main
from llmmap.pddl.parser import parse_problem

from .conftest import FIXTURES


def run_cli(*args) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, "-m", "llmmap.cli", *args], capture_output=True, text=True, timeout=120
    )


def test_tasks_lists_the_papers_four_families_the_mixed_ones_and_the_cell_ones(capsys):
    assert main(["tasks", "--json"]) == 0
    assert set(json.loads(capsys.readouterr().out)) == {
        "servewater",
        "servefruit",
        *(f"stackblock-{n}" for n in range(4, 11)),
        "rearrange",
        "serve-both",
        "stack-and-serve",
        "handover-chain",
        "servefruit-far",
    }


def test_generate_is_deterministic_per_seed(tmp_path):
    paths = [tmp_path / f"{n}.json" for n in ("a", "b", "c")]
    for path, seed in zip(paths, (7, 7, 8), strict=True):
        assert (
            main(["generate", "--task", "stackblock-5", "--seed", str(seed), "-o", str(path)]) == 0
        )
    assert paths[0].read_text() == paths[1].read_text() != paths[2].read_text()


def test_plan_writes_json_and_pddl_that_validate(tmp_path):
    task, plan, pddl = tmp_path / "task.json", tmp_path / "plan.json", tmp_path / "pddl"
    assert main(["generate", "--task", "servewater", "--seed", "3", "-o", str(task)]) == 0
    assert (
        main(["plan", "--task-file", str(task), "--json", str(plan), "--pddl-dir", str(pddl)]) == 0
    )
    data = json.loads(plan.read_text())
    assert data["format"] == "llmmap.plan/1" and data["makespan"] == len(data["steps"])
    assert "(define (domain bimanual)" in (pddl / "domain.pddl").read_text()
    assert "(:goal" in (pddl / "problem.pddl").read_text()
    assert main(["validate", str(task), str(plan)]) == 0


def test_validate_rejects_a_broken_plan_naming_the_step(tmp_path, capsys):
    task, plan = tmp_path / "task.json", tmp_path / "plan.json"
    main(["generate", "--task", "stackblock-4", "--seed", "1", "-o", str(task)])
    main(["plan", "--task-file", str(task), "--json", str(plan)])
    data = json.loads(plan.read_text())
    del data["steps"][0]
    data["order"] = []
    plan.write_text(json.dumps(data))
    capsys.readouterr()
    assert main(["validate", str(task), str(plan)]) == 1
    assert "invalid: step 1" in capsys.readouterr().out


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["plan", "--task-file", "no/such/task.json"], "task file not found: no/such/task.json"),
        (["plan", "--task", "stackblock-11"], "unknown"),
        (["generate", "--task", "juggling"], "juggling"),
        (
            ["validate", "MALFORMED", str(FIXTURES / "handover_two_blocks.plan.json")],
            "not valid JSON",
        ),
    ],
)
def test_bad_input_exits_2_with_one_line(tmp_path, args, message):
    bad = tmp_path / "bad.json"
    bad.write_text('{"format": "llmmap.task/1", ')
    args = [str(bad) if a == "MALFORMED" else a for a in args]
    result = run_cli(*args)
    assert result.returncode == 2
    assert message in result.stderr
    assert len(result.stderr.strip().splitlines()) == 1 and "Traceback" not in result.stderr


def test_a_task_whose_goal_names_an_unknown_object_is_bad_input(tmp_path):
    task = tmp_path / "task.json"
    main(["generate", "--task", "servewater", "--seed", "0", "-o", str(task)])
    data = json.loads(task.read_text())
    data["goal_pddl"] = "(and (has_water green_cup))"
    task.write_text(json.dumps(data))
    result = run_cli("validate", str(task), str(FIXTURES / "handover_two_blocks.plan.json"))
    assert result.returncode == 2 and "unknown object 'green_cup'" in result.stderr


def test_a_plan_made_under_free_fails_validate_under_safe_naming_the_rule(tmp_path, capsys):
    """StackBlock-5 seed 0: the paper's free semantics let the right hand stack over the tray
    while the left hand grasps a block on the right side; safe plans one step more."""
    task, free, safe, pddl = (tmp_path / n for n in ("task.json", "free.json", "safe.json", "p"))
    assert main(["generate", "--task", "stackblock-5", "--seed", "0", "-o", str(task)]) == 0
    plan = ["plan", "--task-file", str(task), "--json"]
    assert main([*plan, str(free), "--parallel", "free"]) == 0
    assert main([*plan, str(safe), "--pddl-dir", str(pddl)]) == 0
    free_plan, safe_plan = (json.loads(p.read_text()) for p in (free, safe))
    assert free_plan["stats"]["parallel"] == "free" and safe_plan["stats"]["parallel"] == "safe"
    assert safe_plan["makespan"] == free_plan["makespan"] + 1
    capsys.readouterr()
    assert main(["validate", str(task), str(free)]) == 1
    out = capsys.readouterr().out
    assert out.startswith("invalid: step ") and "(rule arms-cross)" in out
    assert main(["validate", str(task), str(free), "--parallel", "free"]) == 0
    assert main(["validate", str(task), str(safe)]) == 0
    problem = (pddl / "problem.pddl").read_text()
    assert "; Parallel steps: --parallel safe." in problem and "outside STRIPS" in problem
    assert parse_problem(problem).name == "stackblock_5_seed0"


@pytest.mark.parametrize(("given", "scanned"), [(None, False), ("", True)])
def test_the_command_skips_pydantics_search_for_plugins_unless_the_user_asks(given, scanned):
    code = (
        "import sys\n"
        "from llmmap import cli\n"
        "sys.argv = ['llmmap', 'tasks', '--json']\n"
        "try:\n"
        "    cli.script()\n"
        "except SystemExit as e:\n"
        "    from pydantic.plugin import _loader\n"
        "    print(e.code, _loader._plugins is not None, file=sys.stderr)\n"
    )
    env = {k: v for k, v in os.environ.items() if k != "PYDANTIC_DISABLE_PLUGINS"}
    if given is not None:
        env["PYDANTIC_DISABLE_PLUGINS"] = given
    run = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True)
    assert run.stderr.split() == ["0", str(scanned)]


@pytest.mark.parametrize("command", [["tasks", "--json"], ["plan", "--task", "stackblock-4"]])
def test_in_a_process_of_its_own_the_setup_is_frozen_out_of_the_collector(capsys, command):
    """A test's process goes on after main(): nothing of it may be frozen, and the collector
    stays on; the `llmmap` command's own process freezes what its setup made (for `plan`, up
    to the planner's start) and turns the collector back on."""
    import gc

    frozen = gc.get_freeze_count()
    assert main(command) == 0
    assert gc.get_freeze_count() == frozen and gc.isenabled()
    try:
        assert main(command, own_process=True) == 0
        assert gc.get_freeze_count() > frozen and gc.isenabled()
    finally:
        gc.unfreeze()
    capsys.readouterr()


def test_a_terminated_plan_says_so_and_leaves_no_planner_behind(tmp_path, own_processes):
    # StackBlock-10 in two piles, seed 2, takes the optimal planner about a minute; SIGTERM,
    # as a job scheduler's cancel sends it, comes a second after the planner's child starts.
    # The folder in the command line marks this run's processes: the command and its forked
    # planner child.
    marker = str(tmp_path / "pddl")
    command = [sys.executable, "-m", "llmmap.cli", "plan", "--task", "stackblock-10x2"]
    run = subprocess.Popen(
        [*command, "--seed", "2", "--pddl-dir", marker], stderr=subprocess.PIPE, text=True
    )
    deadline = time.monotonic() + 60
    while len(own_processes(marker)) < 2:  # the planner's child has started
        assert run.poll() is None and time.monotonic() < deadline, run.stderr.read()
        time.sleep(0.1)
    time.sleep(1.0)
    run.send_signal(signal.SIGTERM)
    assert run.wait(timeout=20) == 143
    assert run.stderr.read().strip() == "llmmap: terminated"
    assert own_processes(marker) == []
