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
from concurrent.futures import FIRST_COMPLETED, Future, ProcessPoolExecutor, wait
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
                      jobs: Iterable[Any]) -> Iterator[tuple[int, Any]]:
        queue = enumerate(jobs)
        running: dict[Future, int] = {}
        try:
            while True:
                for i, job in itertools.islice(queue, self.workers - len(running)):
                    running[self._get_pool().submit(fn, job)] = i
                if not running:
                    return
                done, _ = wait(running, return_when=FIRST_COMPLETED)
                for fut in done:
                    yield running.pop(fut), self._result(fut)
        finally:
            for fut in running:
                fut.cancel()

    def _result(self, fut: Future) -> Any:
        try:
            return fut.result()
        except BrokenProcessPool as e:  # a worker died: start a fresh pool next time
            if self._pool is not None:
                self._pool.shutdown(wait=False, cancel_futures=True)
                self._pool = None
            return WorkerLost(f"a worker process died ({e})")
        except Exception as e:
            return e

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
    """The configured engine; locally, serial for one worker, processes for more."""
    if execution.engine == "ray":
        from tol.evolution.ray_executor import RayExecutor
        return RayExecutor(execution.workers, execution.address, execution.ship_package)
    if execution.processes == 1:
        return SerialExecutor()
    return ProcessExecutor(execution.processes)
