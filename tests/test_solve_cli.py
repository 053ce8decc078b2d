"""`llmmap solve` and `llmmap check` as a user meets them: outputs, files, exit codes."""

import json
import subprocess
import sys

from llmmap.cli import main

from .conftest import IPC_DIR, needs_ipc

pytestmark = needs_ipc
GRIPPER = IPC_DIR / "gripper"


def _gripper(instance: str = "prob01") -> list[str]:
    return [str(GRIPPER / "domain.pddl"), str(GRIPPER / f"{instance}.pddl")]


def test_solve_prints_the_steps_and_writes_json_and_ipc(tmp_path, capsys):
    plan, ipc = tmp_path / "plan.json", tmp_path / "plan.ipc"
    assert main(["solve", *_gripper(), "--json", str(plan), "--ipc", str(ipc)]) == 0
    out = capsys.readouterr().out
    assert "makespan 7 (proven minimal)" in out and "(move rooma roomb)" in out
    data = json.loads(plan.read_text())
    assert data["format"] == "llmmap.plan/1" and data["makespan"] == 7
    lines = ipc.read_text().splitlines()
    assert lines[0].startswith("(") and lines[-1] == f"; cost = {len(lines) - 1} (unit cost)"
    assert main(["check", *_gripper(), str(plan)]) == 0
    assert main(["check", *_gripper(), str(ipc)]) == 0
    assert "valid: 11 steps, 11 actions" in capsys.readouterr().out


def test_check_names_the_failing_step_and_exits_1(tmp_path, capsys):
    ipc = tmp_path / "plan.ipc"
    ipc.write_text("(move rooma roomb)\n(pick ball1 rooma left)\n")
    assert main(["check", *_gripper(), str(ipc)]) == 1
    out = capsys.readouterr().out
    assert "invalid: step 2" in out and "(at-robby rooma)" in out and "rule precondition" in out


def _run(*args) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, "-m", "llmmap.cli", *args], capture_output=True, text=True, timeout=120
    )


def test_bad_input_exits_2_with_one_line(tmp_path):
    broken = tmp_path / "problem.pddl"
    broken.write_text((GRIPPER / "prob01.pddl").read_text().replace("(free left)", "(fre left)"))
    for args in (
        ["solve", str(GRIPPER / "domain.pddl"), str(broken)],
        ["solve", *_gripper(), "--agent-type", "robot"],
        ["check", *_gripper(), str(tmp_path / "missing.plan")],
    ):
        result = _run(*args)
        assert result.returncode == 2, result.stderr
        assert len(result.stderr.strip().splitlines()) == 1 and "Traceback" not in result.stderr


def test_a_plan_not_found_in_time_exits_4():
    result = _run("solve", *_gripper("prob20"), "--timeout", "0.5")
    assert result.returncode == 4, result.stderr
    assert "llmmap: error:" in result.stderr
