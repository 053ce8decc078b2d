"""`bench --execute sim` and `plan --simulate`: the simulator after the planner."""

from __future__ import annotations

import importlib.util

import pytest

from llmmap.cli import main
from llmmap.evaluate.store import read_records

if not all(importlib.util.find_spec(m) for m in ("mujoco", "mink", "gymnasium_robotics")):
    pytest.skip("the simulator extra is not installed", allow_module_level=True)


@pytest.mark.slow
def test_the_bench_records_and_reports_both_verdicts(tmp_path, capsys):
    out = tmp_path / "store"
    args = ["bench", "--runs", "1", "--methods", "llm+map", "--families", "servefruit"]
    assert main([*args, "--execute", "sim", "--out", str(out)]) == 0
    (record,) = read_records(out)
    assert record.success  # the executor's verdict stays in `success`
    assert record.sim_success is not None and record.sim_s > 1.0
    assert record.sim_arm_arm_contacts is not None
    assert (record.sim_failure is None) == record.sim_success
    assert "simulated" in capsys.readouterr().out  # the closing table has the second rate
    assert main(["report", str(out)]) == 0
    assert "Success rate on the simulated arms" in (out / "report" / "report.md").read_text()


@pytest.mark.slow
def test_plan_simulate_runs_the_plan_it_made_and_exits_by_both_verdicts(tmp_path, capsys):
    out = tmp_path / "sim"
    code = main(["plan", "--task", "stackblock-4", "--seed", "0", "--simulate", str(out)])
    printed = capsys.readouterr().out
    verdict = next(line for line in printed.splitlines() if line.startswith("simulated:"))
    assert code == (0 if verdict.startswith("simulated: success") else 1)
    assert (out / "keyframes.png").is_file() and (out / "plan.mp4").is_file()
