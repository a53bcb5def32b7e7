"""Where newborns learn: a small executor interface and two engines.

The loop hands an executor a function and a list of jobs and reads back
``(index, result)`` pairs in whatever order they finish; a job that raised (or whose
worker process died) comes back as the exception. That is all a distributed engine
(Ray, say) has to provide to drop in. Results never depend on the engine: every job
carries its own seeds, and BLAS is held to one thread inside each job.
"""

from __future__ import annotations

import os
from collections.abc import Callable, Iterator, Sequence
from concurrent.futures import Future, ProcessPoolExecutor, as_completed
from concurrent.futures.process import BrokenProcessPool
from dataclasses import dataclass
from typing import Any, Literal, Protocol

from tol.config import Node, setting


@dataclass(frozen=True)
class ExecutionConfig(Node):
    """Where the work runs; it never changes what is computed."""

    engine: Literal["local"] = setting("local", "'local': worker processes on this machine")
    workers: int = setting(0, "parallel workers (0: one per core)", low=0)

    @property
    def processes(self) -> int:
        """How many workers run at once."""
        return self.workers or os.cpu_count() or 1


class Executor(Protocol):
    def map_unordered(self, fn: Callable[[Any], Any],
                      jobs: Sequence[Any]) -> Iterator[tuple[int, Any]]:
        """Run ``fn(job)`` for every job; yield (index, result or exception) as they end."""
        ...

    def close(self) -> None: ...


class SerialExecutor:
    """Everything in this process, one job after another."""

    workers = 1

    def map_unordered(self, fn: Callable[[Any], Any],
                      jobs: Sequence[Any]) -> Iterator[tuple[int, Any]]:
        for i, job in enumerate(jobs):
            try:
                yield i, fn(job)
            except Exception as e:  # a failed job is reported, not fatal
                yield i, e

    def close(self) -> None:
        pass


class ProcessExecutor:
    """A pool of local worker processes."""

    def __init__(self, workers: int) -> None:
        self.workers = workers
        self._pool: ProcessPoolExecutor | None = None

    def _get_pool(self) -> ProcessPoolExecutor:
        if self._pool is None:
            self._pool = ProcessPoolExecutor(max_workers=self.workers,
                                             initializer=watch_parent, initargs=(os.getpid(),))
        return self._pool

    def map_unordered(self, fn: Callable[[Any], Any],
                      jobs: Sequence[Any]) -> Iterator[tuple[int, Any]]:
        pool = self._get_pool()
        futures: dict[Future, int] = {pool.submit(fn, job): i for i, job in enumerate(jobs)}
        for fut in as_completed(futures):
            try:
                yield futures[fut], fut.result()
            except BrokenProcessPool as e:  # a worker died: start a fresh pool next time
                if self._pool is not None:
                    self._pool.shutdown(wait=False, cancel_futures=True)
                    self._pool = None
                yield futures[fut], e
            except Exception as e:
                yield futures[fut], e

    def close(self) -> None:
        if self._pool is not None:
            self._pool.shutdown(cancel_futures=True)
            self._pool = None


PARENT_CHECK_SECONDS = 0.5


def watch_parent(parent: int) -> None:
    """Run in every worker process: end it within a second of its parent, however the
    parent ended (kill -9 included), instead of computing on as an orphan. A thread polls
    the parent pid; re-parenting (to init or a subreaper) changes it."""
    import threading
    import time

    def watch() -> None:
        while os.getppid() == parent:
            time.sleep(PARENT_CHECK_SECONDS)
        os._exit(1)

    threading.Thread(target=watch, name="tol-parent-watch", daemon=True).start()


def make_executor(execution: ExecutionConfig) -> Executor:
    """Serial for one worker, local processes for more (0 = all cores)."""
    if execution.processes == 1:
        return SerialExecutor()
    return ProcessExecutor(execution.processes)
