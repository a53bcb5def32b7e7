"""The local engines: every job in this process, or a pool of worker processes that end
with their parent however it ends."""

from __future__ import annotations

import itertools
import multiprocessing
import os
from collections.abc import Callable, Iterable, Iterator
from concurrent.futures import (
    FIRST_COMPLETED,
    CancelledError,
    Future,
    ProcessPoolExecutor,
    wait,
)
from concurrent.futures.process import BrokenProcessPool
from typing import Any

from tol.core.errors import MachineError
from tol.execution.base import WorkerLost


class SerialExecutor:
    """Everything in this process, one job after another."""

    workers = 1

    def map_unordered(self, fn: Callable[[Any], Any],
                      jobs: Iterable[Any]) -> Iterator[tuple[int, Any]]:
        for i, job in enumerate(jobs):
            try:
                yield i, fn(job)
            except Exception as e:  # a failed job is reported, not fatal
                yield i, e

    def close(self) -> None:
        pass


class ProcessExecutor:
    """A pool of local worker processes; a pool broken by a dead worker is replaced."""

    def __init__(self, workers: int) -> None:
        """Checks now that worker processes can start, before the caller makes anything:
        their queues need POSIX semaphores, which live in the shared memory (/dev/shm)."""
        try:
            multiprocessing.get_context().Lock()
        except OSError as e:
            raise MachineError(f"cannot start {workers} worker processes: {e.strerror} in the "
                               "shared memory (/dev/shm); free space there, or run with "
                               "--workers 1") from None
        self.workers = workers
        self._pool: ProcessPoolExecutor | None = None
        self._running: dict[Future, tuple[int, ProcessPoolExecutor]] = {}

    def _get_pool(self) -> ProcessPoolExecutor:
        if self._pool is None:
            self._pool = ProcessPoolExecutor(max_workers=self.workers, initializer=watch_parent)
        return self._pool

    def _discard(self, pool: ProcessPoolExecutor) -> None:
        pool.shutdown(wait=False, cancel_futures=True)
        if self._pool is pool:
            self._pool = None

    def _submit(self, fn: Callable[[Any], Any], job: Any) -> tuple[Future, ProcessPoolExecutor]:
        pool = self._get_pool()
        try:
            return pool.submit(fn, job), pool
        except BrokenProcessPool:  # a worker died since the last result: a fresh pool
            self._discard(pool)
            pool = self._get_pool()
            return pool.submit(fn, job), pool

    def map_unordered(self, fn: Callable[[Any], Any],
                      jobs: Iterable[Any]) -> Iterator[tuple[int, Any]]:
        queue = enumerate(jobs)
        running = self._running
        try:
            while True:
                for i, job in itertools.islice(queue, self.workers - len(running)):
                    fut, pool = self._submit(fn, job)
                    running[fut] = (i, pool)
                if not running:
                    return
                done, _ = wait(running, return_when=FIRST_COMPLETED)
                for fut in done:
                    i, pool = running.pop(fut)
                    yield i, self._result(fut, pool)
        finally:
            for fut in running:
                fut.cancel()

    def _result(self, fut: Future, pool: ProcessPoolExecutor) -> Any:
        try:
            return fut.result()
        except (BrokenProcessPool, CancelledError) as e:  # its worker (or a neighbour) died
            if pool is self._pool:  # not a stale future of a pool already replaced
                self._discard(pool)
            return WorkerLost(f"a worker process died ({type(e).__name__}: {e})")
        except Exception as e:
            return e

    def close(self) -> None:
        """End the workers: at once if jobs are still running (the caller stopped: Ctrl-C,
        SIGTERM, an error while storing), else after their queue is empty."""
        if self._pool is None:
            return
        if any(not f.done() for f in self._running):
            # cancel() cannot stop a running job; without this the shutdown would wait
            # for every learning run in flight to finish
            for proc in list(getattr(self._pool, "_processes", {}).values()):
                proc.terminate()
            self._pool.shutdown(wait=False, cancel_futures=True)
        else:
            self._pool.shutdown(cancel_futures=True)
        self._running.clear()
        self._pool = None


PARENT_CHECK_SECONDS = 0.5


def watch_parent() -> None:
    """Run in every worker process: end it within a second of its parent, however the
    parent ended (kill -9 included), instead of computing on as an orphan. A thread polls
    the parent pid, taken when the worker starts (the main process, or a fork server
    that ends with it); re-parenting (to init or a subreaper) changes it."""
    import threading
    import time

    parent = os.getppid()

    def watch() -> None:
        while os.getppid() == parent:
            time.sleep(PARENT_CHECK_SECONDS)
        os._exit(1)

    threading.Thread(target=watch, name="tol-parent-watch", daemon=True).start()
