"""The benchmark scripts the README gives, run end to end on the smallest settings."""

import json
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).parents[1]


def test_planner_benchmark_prints_and_saves_its_scaling_table(tmp_path):
    # The scaling families are the generator's (stackblock-6x2); the table once sorted them
    # by a number it parsed out of the name and crashed after all the measurements.
    out = tmp_path / "planners.json"
    command = [sys.executable, str(ROOT / "benchmarks" / "planners.py"), "--planners", "optimal"]
    command += ["--families", "servewater", "--seeds", "1", "--scaling", "6"]
    command += ["--scaling-planners", "optimal", "--process-seeds", "0", "--out", str(out)]
    run = subprocess.run(command, capture_output=True, text=True, timeout=300, cwd=tmp_path)
    assert run.returncode == 0, run.stderr[-2000:]
    assert "## Scaling: StackBlock in 2 piles" in run.stdout
    assert "| stackblock-6x2 | optimal | 1/1 |" in run.stdout
    saved = json.loads(out.read_text())
    assert [r["family"] for r in saved["scaling"]] == ["stackblock-6x2"]
    assert all(r["ok"] for r in saved["rows"] + saved["scaling"])
