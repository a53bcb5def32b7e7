"""Where jobs run: a small executor interface and its engines.

The loop hands an executor a function and a list of jobs and reads back
``(index, result)`` pairs in whatever order they finish; a job that raised comes back as
its exception, a job whose worker process (or node) died as :class:`WorkerLost`. Local
engines are here; the Ray engine is :mod:`tol.evolution.ray_executor`. Results never
depend on the engine: every job carries its own seeds, and BLAS is held to
``JOB_THREADS`` inside each job.
"""

from __future__ import annotations

import itertools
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
from dataclasses import dataclass
from typing import Any, Literal, Protocol

from tol.config import ConfigError, Node, setting

JOB_THREADS = 1  # BLAS threads (and so CPUs) a job uses


class WorkerLost(Exception):
    """A job died with its worker process or node, not by its own fault: worth retrying."""


@dataclass(frozen=True)
class ExecutionConfig(Node):
    """Where the work runs; it never changes what is computed."""

    engine: Literal["local", "ray"] = setting(
        "local", "'local' (processes on this machine) or 'ray' (a Ray cluster; pip install "
        "'tol[ray]')")
    workers: int = setting(0, "parallel workers (0: one per core, here or of the Ray cluster)",
                           low=0)
    address: str = setting("", "Ray cluster: 'auto', 'host:port', 'ray://host:port'; empty "
                               "starts one here")
    ship_package: bool = setting(False, "upload this tol package to the Ray workers "
                                        "(runtime_env) instead of theirs")

    def check(self) -> None:
        if self.engine == "local" and (self.address or self.ship_package):
            key = "address" if self.address else "ship_package"
            raise ConfigError(key, "is only used with engine = 'ray' (--executor ray)")

    @property
    def processes(self) -> int:
        """How many local workers run at once."""
        return self.workers or os.cpu_count() or 1


class Executor(Protocol):
    """Runs jobs, at most ``workers`` at once.

    ``jobs`` is read lazily: a job is taken only when a worker is free, so a caller can
    decide the next job from the results so far (asynchronous evolution does)."""

    workers: int

    def map_unordered(self, fn: Callable[[Any], Any],
                      jobs: Iterable[Any]) -> Iterator[tuple[int, Any]]:
        """Run ``fn(job)`` for every job; yield (index, result or exception) as they end."""
        ...

    def close(self) -> None: ...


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


def make_executor(execution: ExecutionConfig) -> Executor:
    """The configured engine; locally, serial for one worker, processes for more."""
    if execution.engine == "ray":
        from tol.evolution.ray_executor import RayExecutor
        return RayExecutor(execution.workers, execution.address, execution.ship_package)
    if execution.processes == 1:
        return SerialExecutor()
    return ProcessExecutor(execution.processes)
