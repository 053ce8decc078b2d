import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from llmmap.errors import PlannerCrashed, PlannerTimeout, Unsolvable
from llmmap.plan.deadline import meanwhile, run_with_deadline


def double(x: int) -> int:
    return 2 * x


def hang(pid_file: str) -> None:
    # One grandchild stays in the child's group, one leaves it as engines do.
    kept = subprocess.Popen(["sleep", "100"])
    escaped = subprocess.Popen(["sleep", "100"], start_new_session=True)
    Path(pid_file).write_text(f"{kept.pid} {escaped.pid} {os.getcwd()}")
    time.sleep(100)


def exit_hard() -> None:
    os._exit(3)


def raise_unsolvable() -> None:
    raise Unsolvable("no plan reaches the goal")


def divide_by_zero() -> float:
    return 1 / 0


def unpicklable() -> object:
    return lambda: None


def litter() -> str:
    Path("output.sas").write_text("junk")
    return os.getcwd()


def _dead(pid: int) -> bool:
    """Gone, or a zombie waiting for init to reap it."""
    try:
        stat = Path(f"/proc/{pid}/stat").read_text()
    except FileNotFoundError:
        return True
    return stat[stat.rindex(")") + 2] == "Z"


def _assert_all_gone(pid_file: Path) -> None:
    """Both grandchildren `hang` started are dead (within 5 s) and its folder is removed."""
    kept, escaped, workdir = pid_file.read_text().split()
    deadline = time.monotonic() + 5
    while not (_dead(int(kept)) and _dead(int(escaped))) and time.monotonic() < deadline:
        time.sleep(0.05)
    assert _dead(int(kept)) and _dead(int(escaped))
    assert not Path(workdir).exists()


def test_result_comes_back():
    assert run_with_deadline(double, 21, timeout=10, label="test") == 42


def test_error_of_the_child_is_raised_again():
    with pytest.raises(Unsolvable, match="no plan reaches the goal"):
        run_with_deadline(raise_unsolvable, timeout=10, label="test")


@pytest.mark.parametrize(
    ("fn", "message"),
    [
        (exit_hard, "exit code 3"),
        (divide_by_zero, "ZeroDivisionError"),
        (unpicklable, "could not be sent back"),
    ],
)
def test_a_failing_child_is_a_crash(fn, message):
    with pytest.raises(PlannerCrashed, match=message):
        run_with_deadline(fn, timeout=10, label="test")


def test_hung_child_and_its_grandchildren_are_killed_at_the_deadline(tmp_path):
    pid_file = tmp_path / "pids"
    start = time.monotonic()
    with pytest.raises(PlannerTimeout, match=r"hanger .*1\.5 s"):
        run_with_deadline(hang, str(pid_file), timeout=1.5, label="hanger")
    assert time.monotonic() - start < 2.5
    _assert_all_gone(pid_file)


HANG_UNTIL_TERMINATED = """
import sys
from llmmap.plan.deadline import run_with_deadline
from tests.plan.test_deadline import hang
run_with_deadline(hang, sys.argv[1], timeout=60, label="hanger")
"""


def test_a_terminated_caller_kills_the_child_and_its_grandchildren_first(tmp_path):
    # As a job scheduler's cancel or `timeout` would: SIGTERM to the process that waits.
    pid_file = tmp_path / "pids"
    caller = subprocess.Popen(
        [sys.executable, "-c", HANG_UNTIL_TERMINATED, str(pid_file)],
        cwd=Path(__file__).parents[2],
        stderr=subprocess.PIPE,
    )
    deadline = time.monotonic() + 30
    while not pid_file.exists() or len(pid_file.read_text().split()) < 3:
        assert time.monotonic() < deadline and caller.poll() is None, caller.stderr.read()
        time.sleep(0.05)
    caller.send_signal(signal.SIGTERM)
    assert caller.wait(timeout=10) == 128 + signal.SIGTERM
    _assert_all_gone(pid_file)


def test_a_handler_of_the_callers_own_stays(monkeypatch):
    seen = []
    monkeypatch.setattr(signal, "signal", lambda *a: seen.append(a))
    monkeypatch.setattr(signal, "getsignal", lambda signum: signal.SIG_IGN)
    assert run_with_deadline(double, 21, timeout=10, label="test") == 42
    assert seen == []


def test_child_works_in_its_own_directory_which_is_removed(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    workdir = run_with_deadline(litter, timeout=10, label="test")
    assert Path(workdir) != tmp_path
    assert not Path(workdir).exists()
    assert list(tmp_path.iterdir()) == []


_SET_AFTER_IMPORT: dict[str, str] = {}


def read_parent_state() -> str:
    return _SET_AFTER_IMPORT.get("key", "missing")


def test_the_child_is_forked_so_it_inherits_what_the_parent_holds():
    # Why it is cheap: a forked child starts with the parent's imports and memory, where a
    # spawned one would import everything again (and would not see this value).
    _SET_AFTER_IMPORT["key"] = "inherited"
    try:
        assert run_with_deadline(read_parent_state, timeout=10, label="test") == "inherited"
    finally:
        _SET_AFTER_IMPORT.clear()


def sleep_then_stamp(seconds: float) -> float:
    time.sleep(seconds)
    return time.monotonic()


def test_work_meanwhile_runs_once_while_the_child_works():
    done: list[float] = []
    with meanwhile(lambda: done.append(time.monotonic())):
        child_done = run_with_deadline(sleep_then_stamp, 0.5, timeout=10, label="test")
        assert run_with_deadline(double, 2, timeout=10, label="test") == 4
    assert len(done) == 1
    # Done in the parent before the child's half second was over, not after its answer.
    assert done[0] < child_done
    run_with_deadline(double, 2, timeout=10, label="test")
    assert len(done) == 1  # outside the block, nothing more


def test_work_meanwhile_counts_towards_the_deadline():
    start = time.monotonic()
    with (
        meanwhile(lambda: time.sleep(0.6)),
        pytest.raises(PlannerTimeout, match="within the 1 s limit"),
    ):
        run_with_deadline(sleep_then_stamp, 100, timeout=1, label="test")
    assert time.monotonic() - start < 1.5


def collector_on() -> bool:
    import gc

    return gc.isenabled()


def test_the_child_collects_even_where_the_parent_paused_the_collector():
    import gc

    gc.disable()
    try:
        assert run_with_deadline(collector_on, timeout=10, label="test")
    finally:
        gc.enable()
