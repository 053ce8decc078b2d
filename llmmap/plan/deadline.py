"""Run a planner call in a child process under a hard deadline, and leave nothing behind.

The child is forked (cheap: it inherits every module the parent already imported), leads a
process group of its own, and works in a fresh temporary directory that is also its TMPDIR,
so a planner's files (Fast Downward's output.sas, the engines' plan files) never land in the
caller's working directory.  The parent removes that directory whatever happens.

While the child works the parent only waits, so a caller can hand it work of its own for that
time (`meanwhile`): on a machine of two cores, what comes after the plan (the printer's
imports) is then ready when the plan is.

At the deadline the parent first stops, then kills, the child's whole process tree: the child's
own group, and every descendant found through /proc with any group it leads.  The tree walk is
needed because unified-planning starts engine binaries with `start_new_session=True`, which
takes them out of the child's group; a group kill alone would leave Fast Downward running.
"""

from __future__ import annotations

import contextlib
import gc
import multiprocessing
import os
import shutil
import signal
import tempfile
import threading
import time
import traceback
from collections.abc import Callable, Iterator
from contextvars import ContextVar
from multiprocessing.connection import Connection, wait
from typing import Any, TypeVar

from llmmap.errors import LlmmapError, PlannerCrashed, PlannerTimeout

T = TypeVar("T")

# Fork, not spawn: a spawned child would pay Python start-up and the unified-planning import
# (about 1.4 s) again on every call.
_CONTEXT = multiprocessing.get_context("fork")
# How long a child that has sent its answer may take to exit before it is killed.
_EXIT_GRACE_S = 1.0
# Work to do in this process while the next child works, once: see `meanwhile`.
_MEANWHILE: ContextVar[list[Callable[[], object]] | None] = ContextVar("meanwhile", default=None)


@contextlib.contextmanager
def meanwhile(*work: Callable[[], object]) -> Iterator[None]:
    """Within the block, the first `run_with_deadline` runs `work` in this process once its
    child has started, before it waits for the child's answer; its time counts towards the
    deadline.  Outside any planner call (a planner that needs no child) the work is not done."""
    token = _MEANWHILE.set(list(work))
    try:
        yield
    finally:
        _MEANWHILE.reset(token)


def _do_meanwhile() -> None:
    pending = _MEANWHILE.get()
    while pending:
        pending.pop(0)()


def run_with_deadline(fn: Callable[..., T], *args: Any, timeout: float, label: str) -> T:
    """Return fn(*args) computed in a child process, or raise.

    Raises the LlmmapError the child raised; PlannerTimeout when `timeout` seconds pass first;
    PlannerCrashed when the child dies, fails with any other exception, or cannot send back
    its result."""
    end = time.monotonic() + max(timeout, 0.0)
    workdir = tempfile.mkdtemp(prefix=f"llmmap-{label}-")
    reader, writer = _CONTEXT.Pipe(duplex=False)
    child = _CONTEXT.Process(target=_child_main, args=(writer, workdir, fn, args), daemon=False)
    stack = contextlib.ExitStack()
    answered = False
    try:
        child.start()
        writer.close()
        # Set the group from both sides, so it holds whichever process runs first.
        _set_own_group(child.pid)
        stack.enter_context(_terminate_through_exit())  # after the fork: not the child's
        _do_meanwhile()
        ready = wait([reader, child.sentinel], timeout=max(end - time.monotonic(), 0.0))
        if reader in ready:
            kind, value = _receive(reader)
            answered = kind != "died"
            if kind == "ok":
                return value
            if kind == "error":
                raise value
            if kind == "crash":
                raise PlannerCrashed(f"{label} failed: {value}")
        if ready:
            # The pipe closed without an answer: the child is dying; let it end to say how.
            ended = bool(wait([child.sentinel], timeout=_EXIT_GRACE_S))
            reason = _exit_reason(child.pid, block=ended)
            raise PlannerCrashed(f"{label} died without an answer ({reason})")
        raise PlannerTimeout(f"{label} did not finish within the {timeout:g} s limit")
    finally:
        stack.close()
        _end(child, answered)
        reader.close()
        shutil.rmtree(workdir, ignore_errors=True)


@contextlib.contextmanager
def _terminate_through_exit() -> Iterator[None]:
    """While the child works, SIGTERM (a job scheduler's cancel, `timeout`, `docker stop`) ends
    this process through SystemExit, as Ctrl-C does through KeyboardInterrupt, so that the
    child's tree is killed and its folder removed: killed outright, the process would leave an
    engine running (FMAP holding its port).  A handler the program set itself stays, and only
    the main thread may set one."""
    if (
        threading.current_thread() is not threading.main_thread()
        or signal.getsignal(signal.SIGTERM) is not signal.SIG_DFL
    ):
        yield
        return
    signal.signal(signal.SIGTERM, _exit_on_terminate)
    try:
        yield
    finally:
        signal.signal(signal.SIGTERM, signal.SIG_DFL)


def _exit_on_terminate(signum: int, frame: object) -> None:
    raise SystemExit(128 + signum)


def _receive(reader: Connection) -> tuple[str, Any]:
    try:
        return reader.recv()
    except EOFError:
        return ("died", None)
    except Exception as e:  # an answer that pickled but does not unpickle here
        return ("crash", f"its answer could not be read back: {e!r}")


def _child_main(writer: Connection, workdir: str, fn: Callable[..., Any], args: tuple) -> None:
    # What the child inherited stays alive until it exits: the collector need not visit it.
    # It collects what the child makes, even where the parent paused it while setting up.
    gc.freeze()
    gc.enable()
    _set_own_group(0)
    os.chdir(workdir)
    os.environ["TMPDIR"] = workdir
    tempfile.tempdir = workdir
    message: tuple[str, Any]
    try:
        message = ("ok", fn(*args))
    except LlmmapError as e:
        message = ("error", e)
    except BaseException:  # noqa: B036 - everything the planner throws becomes a crash report
        message = ("crash", traceback.format_exc(limit=-3).strip())
    try:
        writer.send(message)
    except Exception as e:  # the result (or the exception) does not pickle
        writer.send(("crash", f"its answer could not be sent back: {e!r}"))
    writer.close()


def _set_own_group(pid: int) -> None:
    # Fails when the child already set it, or is gone.
    with contextlib.suppress(PermissionError, ProcessLookupError):
        os.setpgid(pid, pid)


def _end(child: multiprocessing.process.BaseProcess, answered: bool) -> None:
    """Kill whatever is left of the child and its descendants, then reap the child."""
    if child.pid is None:
        return
    if not wait([child.sentinel], timeout=_EXIT_GRACE_S if answered else 0.0):
        _kill_tree(child.pid)
    # Not reaped yet, so the group id cannot have been reused: this catches any background
    # process the child left in its group.
    _killpg(child.pid, signal.SIGKILL)
    child.join()


def _kill_tree(root: int) -> None:
    """Stop every process of the tree first, so none forks while it is read, then kill all."""
    stopped: set[int] = set()
    _killpg(root, signal.SIGSTOP)
    while True:
        tree = {root, *_descendants(root)}
        new = tree - stopped
        if not new:
            break
        for pid in new:
            _signal(pid, signal.SIGSTOP)
        stopped |= new
    groups = {root} | {pid for pid in stopped if _pgid(pid) == pid}
    for pid in stopped:
        _signal(pid, signal.SIGKILL)
    for group in groups:
        _killpg(group, signal.SIGKILL)


def _descendants(root: int) -> set[int]:
    children: dict[int, list[int]] = {}
    try:
        entries = os.listdir("/proc")
    except OSError:
        return set()  # no /proc: the group kill has to do
    for entry in entries:
        if not entry.isdigit():
            continue
        try:
            with open(f"/proc/{entry}/stat", "rb") as f:
                stat = f.read()
        except OSError:
            continue
        # "pid (comm) state ppid ...": comm may hold spaces and parentheses.
        ppid = int(stat[stat.rindex(b")") + 2 :].split()[1])
        children.setdefault(ppid, []).append(int(entry))
    out: set[int] = set()
    todo = [root]
    while todo:
        for kid in children.get(todo.pop(), ()):
            if kid not in out:
                out.add(kid)
                todo.append(kid)
    return out


def _pgid(pid: int) -> int | None:
    try:
        return os.getpgid(pid)
    except ProcessLookupError:
        return None


def _signal(pid: int, sig: int) -> None:
    with contextlib.suppress(ProcessLookupError, PermissionError):
        os.kill(pid, sig)


def _killpg(pgid: int, sig: int) -> None:
    with contextlib.suppress(ProcessLookupError, PermissionError):
        os.killpg(pgid, sig)


def _exit_reason(pid: int, block: bool) -> str:
    """Say how the child ended, without reaping it.

    Its sentinel closes a moment before it becomes waitable, so once the sentinel is ready
    (`block`) waiting is short and safe."""
    flags = os.WEXITED | os.WNOWAIT | (0 if block else os.WNOHANG)
    try:
        info = os.waitid(os.P_PID, pid, flags)
    except ChildProcessError:
        return "exit status unknown"
    if info is None:
        return "exit status unknown"
    if info.si_code == os.CLD_EXITED:
        return f"exit code {info.si_status}"
    try:
        return f"killed by {signal.Signals(info.si_status).name}"
    except ValueError:
        return f"killed by signal {info.si_status}"
