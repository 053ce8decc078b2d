"""Where instances run: in this process, in a local process pool, or on a Ray cluster.

Each executor maps a picklable function over picklable jobs and yields the results as they
finish, in any order.  Only the caller writes the store, so every backend has the same
store and resume semantics; closing the iterator early (Ctrl-C, an error) stops the work
still in flight, which a later `--resume` runs again."""

from __future__ import annotations

import ctypes
import multiprocessing
import signal
import sys
from collections.abc import Callable, Iterator, Sequence
from concurrent.futures import FIRST_COMPLETED, Future, ProcessPoolExecutor, wait
from concurrent.futures.process import BrokenProcessPool
from typing import Protocol, TypeVar

from llmmap.errors import InputError, LlmmapError

J = TypeVar("J")
R = TypeVar("R")

EXECUTORS = ("local", "ray")
RAY_INSTALL = "pip install 'llmmap[ray]'"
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
    this machine, else a new local one.  llmmap must be importable on every node."""

    def __init__(self, workers: int, address: str | None = None) -> None:
        try:
            import ray
        except ImportError:
            raise InputError(f"--executor ray needs Ray: {RAY_INSTALL}") from None
        self.ray = ray
        self.workers = workers
        self.address = address

    def map(self, fn: Callable[[J], R], jobs: Sequence[J]) -> Iterator[R]:
        ray = self.ray
        ray.init(address=self.address, ignore_reinit_error=True)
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


def make_executor(kind: str, workers: int, address: str | None = None) -> Executor:
    if workers < 1:
        raise InputError(f"-j must be at least 1, got {workers}")
    if kind == "ray":
        return RayExecutor(workers, address)
    if kind != "local":
        raise InputError(f"unknown executor {kind!r}; choose one of: {', '.join(EXECUTORS)}")
    return InlineExecutor() if workers == 1 else ProcessExecutor(workers)
