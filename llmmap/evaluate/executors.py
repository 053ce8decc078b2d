"""Where instances run: in this process, in a local process pool, or on a Ray cluster.

Each executor maps a picklable function over picklable jobs and yields the results as they
finish, in any order.  Only the caller writes the store, so every backend has the same
store and resume semantics; closing the iterator early (Ctrl-C, an error) stops the work
still in flight, which a later `--resume` runs again."""

from __future__ import annotations

import ctypes
import logging
import multiprocessing
import os
import signal
import socket
import sys
import threading
from collections.abc import Callable, Iterator, Sequence
from concurrent.futures import FIRST_COMPLETED, Future, ProcessPoolExecutor, wait
from concurrent.futures.process import BrokenProcessPool
from pathlib import Path
from typing import Protocol, TypeVar
from urllib.parse import urlsplit

from llmmap.errors import InputError, LlmmapError

J = TypeVar("J")
R = TypeVar("R")

EXECUTORS = ("local", "ray")
RAY_INSTALL = "pip install 'llmmap[ray]'"
RAY_CONNECT_TIMEOUT_S = 5.0  # a TCP connect to the cluster address
RAY_INIT_TIMEOUT_S = 60.0  # ray.init against an address that accepts connections
RAY_TOKEN_FILE = "~/.ray/auth_token"  # where `ray get-auth-token --generate` writes it
_STOP_GRACE_S = 5.0
PR_SET_PDEATHSIG = 1  # from <linux/prctl.h>


class Executor(Protocol):
    def map(self, fn: Callable[[J], R], jobs: Sequence[J]) -> Iterator[R]: ...


class WorkerDied(LlmmapError):
    """A worker process vanished (killed, out of memory, a crash in native code)."""

    exit_code = 1


class InlineExecutor:
    """One instance at a time in this process: for -j 1, where a pool only adds start-up."""

    def map(self, fn: Callable[[J], R], jobs: Sequence[J]) -> Iterator[R]:
        for job in jobs:
            yield fn(job)


def _init_worker() -> None:
    # Ctrl-C reaches the whole process group; only the parent should act on it.
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    if sys.platform == "linux":
        # Die with the parent: a bench killed with SIGKILL must not leave workers still
        # planning (or paying for LLM calls) whose results nobody will record.
        libc = ctypes.CDLL(None, use_errno=True)
        libc.prctl(PR_SET_PDEATHSIG, signal.SIGKILL)


def _stop_children() -> None:
    children = multiprocessing.active_children()
    for child in children:
        child.terminate()
    for child in children:
        child.join(_STOP_GRACE_S)
        if child.is_alive():
            child.kill()


class ProcessExecutor:
    """At most `workers` instances at once, each in a worker process of this machine."""

    def __init__(self, workers: int) -> None:
        self.workers = workers

    def map(self, fn: Callable[[J], R], jobs: Sequence[J]) -> Iterator[R]:
        # spawn, not fork: the progress bar runs a thread, and forking a threaded process
        # can copy a held lock into the child.
        pool = ProcessPoolExecutor(
            self.workers,
            mp_context=multiprocessing.get_context("spawn"),
            initializer=_init_worker,
        )
        pending: set[Future[R]] = {pool.submit(fn, job) for job in jobs}
        try:
            while pending:
                done, pending = wait(pending, return_when=FIRST_COMPLETED)
                for future in done:
                    try:
                        yield future.result()
                    except BrokenProcessPool as e:
                        raise WorkerDied(
                            f"a worker process died ({e}); the store keeps every finished "
                            "instance: rerun with --resume"
                        ) from None
        finally:
            if pending:
                pool.shutdown(wait=False, cancel_futures=True)
                _stop_children()
            else:
                pool.shutdown()


class RayExecutor:
    """At most `workers` instances in flight on a Ray cluster (or a local Ray instance).

    `address` is passed to `ray.init`: None means $RAY_ADDRESS, else a cluster started on
    this machine, else a new local one.  It connects at once, so a cluster that is down or
    refuses this machine fails before the store is touched.  The driver's llmmap is shipped
    to the workers (a `py_modules` runtime env), so every record comes from the code that
    writes the store; its dependencies must be installed on every node."""

    def __init__(
        self,
        workers: int,
        address: str | None = None,
        connect_timeout_s: float = RAY_INIT_TIMEOUT_S,
    ) -> None:
        try:
            import ray
        except ImportError:
            raise InputError(f"--executor ray needs Ray: {RAY_INSTALL}") from None
        self.ray = ray
        self.workers = workers
        self.address = address
        _connect(ray, address, connect_timeout_s)

    def map(self, fn: Callable[[J], R], jobs: Sequence[J]) -> Iterator[R]:
        ray = self.ray
        remote = ray.remote(fn)
        queue = iter(jobs)
        pending = []
        try:
            while True:
                # Keep a bounded number in flight: a sweep is thousands of LLM calls, and a
                # provider's rate limit is per account, not per node.
                for job in queue:
                    pending.append(remote.remote(job))
                    if len(pending) >= self.workers:
                        break
                if not pending:
                    return
                done, pending = ray.wait(pending, num_returns=1)
                yield ray.get(done[0])
        finally:
            for ref in pending:
                ray.cancel(ref, force=True)


def _connect(ray, address: str | None, timeout_s: float) -> None:
    target = address or os.environ.get("RAY_ADDRESS") or None
    _check_listening(target)
    where = f"Ray cluster {target}" if target else "the Ray cluster"
    # Something that accepts connections but is not a Ray head (the dashboard's port, the
    # client port without ray://) keeps ray.init retrying for minutes: give up on it here.
    # Starting a new local instance has no such failure, and may be slow on a busy machine.
    try:
        _init_within(ray, address, None if target in (None, "local") else timeout_s)
    except _NoAnswer:
        raise InputError(
            f"{where} accepted a connection but did not answer as a Ray cluster within "
            f"{timeout_s:g} s: give the head's GCS address (HOST:6379 by default, as `ray "
            "start --head` prints) or ray://HOST:10001"
        ) from None
    except Exception as e:  # a token, a version mismatch, no cluster found for "auto", ...
        if type(e).__name__ == "AuthenticationError":
            raise InputError(_token_advice(where)) from None
        raise InputError(f"cannot use {where}: {_first_line(e)}") from None


class _NoAnswer(Exception):
    pass


def _init_within(ray, address: str | None, timeout_s: float | None) -> None:
    """ray.init in a thread, so that waiting for it can end; what it raised is raised here."""
    import llmmap

    package = str(Path(llmmap.__file__).parent)
    failed: list[BaseException] = []
    done = threading.Event()

    def init() -> None:
        try:
            ray.init(
                address=address,
                ignore_reinit_error=True,
                # Ray's notes on connecting, and its warning that it ran off the main thread,
                # would bury the bench's own output: a progress bar, or one line on failure.
                logging_level=logging.ERROR,
                # A path, not the module: Ray Client (ray://) pickles the runtime env.
                runtime_env={"py_modules": [package], "excludes": ["__pycache__"]},
            )
        except BaseException as e:
            failed.append(e)
        done.set()

    threading.Thread(target=init, name="ray.init", daemon=True).start()
    if not done.wait(timeout_s):
        raise _NoAnswer
    if failed:
        raise failed[0]


def _check_listening(address: str | None) -> None:
    """Ray retries an address nobody listens on for minutes: try a TCP connect first."""
    if address in (None, "auto", "local"):
        return  # Ray looks for a cluster on this machine, or starts one
    where = urlsplit(address if "://" in address else f"//{address}")
    try:
        port = where.port
    except ValueError:
        raise InputError(f"Ray address {address!r} is not HOST:PORT or ray://HOST:PORT") from None
    if not where.hostname or port is None:
        raise InputError(f"Ray address {address!r} is not HOST:PORT or ray://HOST:PORT")
    try:
        socket.create_connection((where.hostname, port), timeout=RAY_CONNECT_TIMEOUT_S).close()
    except OSError as e:
        raise InputError(
            f"no Ray cluster at {address} ({e.strerror or e}): start one with `ray start "
            "--head`, or give its address with --ray-address or $RAY_ADDRESS"
        ) from None


def _token_advice(where: str) -> str:
    """What to do about a token Ray refused; Ray's own text is a paragraph."""
    source = _token_source()
    if source is None:
        problem = f"{where} needs an authentication token and this machine has none"
        # Ray's message for a missing token also covers this case, which looks the same.
        unless = " (if it runs with RAY_AUTH_MODE=disabled, set RAY_AUTH_MODE=disabled here)"
    else:
        problem, unless = f"{where} refused the authentication token in {source}", ""
    return (
        f"{problem}: run `ray get-auth-token` on its head node and put the token in "
        f"{RAY_TOKEN_FILE} here (or in $RAY_AUTH_TOKEN); for a cluster of your own, run "
        f"`ray get-auth-token --generate` before `ray start`{unless}"
    )


def _token_source() -> str | None:
    """Where Ray takes this machine's token from, in Ray's order of precedence."""
    if os.environ.get("RAY_AUTH_TOKEN"):
        return "$RAY_AUTH_TOKEN"
    if os.environ.get("RAY_AUTH_TOKEN_PATH"):
        return os.environ["RAY_AUTH_TOKEN_PATH"]
    return RAY_TOKEN_FILE if Path(RAY_TOKEN_FILE).expanduser().exists() else None


def _first_line(error: Exception) -> str:
    return (str(error).strip().splitlines() or [type(error).__name__])[0]


def make_executor(kind: str, workers: int, address: str | None = None) -> Executor:
    if workers < 1:
        raise InputError(f"-j must be at least 1, got {workers}")
    if kind == "ray":
        return RayExecutor(workers, address)
    if kind != "local":
        raise InputError(f"unknown executor {kind!r}; choose one of: {', '.join(EXECUTORS)}")
    return InlineExecutor() if workers == 1 else ProcessExecutor(workers)
