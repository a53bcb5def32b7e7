"""Where jobs run: a small executor interface, its settings and what a lost job is.

A caller (evolution's loops, a comparison, a study) hands an executor a function and a
list of jobs and reads back ``(index, result)`` pairs in whatever order they finish; a
job that raised comes back as its exception, a job whose worker process (or node) died
as :class:`WorkerLost`. The engines are found by name on :data:`ENGINES`: tol's own,
:mod:`tol.execution.local` and :mod:`tol.execution.ray_engine` (declared here, made in
:mod:`tol.execution.engines`), and ``module:function`` of the user's,
``function(execution) -> executor`` (a GPU batch engine, say);
:func:`tol.execution.engines.make_executor` makes the one configured.
Results never depend on the engine: every job carries its own seeds, and BLAS is held to
``JOB_THREADS`` inside each job.
"""

from __future__ import annotations

import os
from collections.abc import Callable, Iterable, Iterator
from dataclasses import dataclass
from typing import Any, Protocol

from tol.core.registry import Registry
from tol.core.settings import ConfigError, Node, setting

JOB_THREADS = 1  # BLAS threads (and so CPUs) a job uses
MAX_WORKERS = 100_000  # jobs in flight on the largest Ray cluster tol is meant for


class WorkerLost(Exception):
    """A job died with its worker process or node, not by its own fault: worth retrying."""


# tol's own engines are in tol.execution.engines, beside make_executor, which checks the
# name (one line if unknown) before anything is made
ENGINES = Registry("execution engine", builtins={
    name: f"tol.execution.engines:{name}" for name in ("local", "ray")})


@dataclass(frozen=True)
class ExecutionConfig(Node):
    """Where the work runs; it never changes what is computed."""

    engine: str = setting(
        "local", "'local' (processes on this machine), 'ray' (a Ray cluster; pip install "
        "'tol[ray]') or 'module:function' for your own: function(execution) -> an executor")
    workers: int = setting(0, "parallel workers (0: one per core, here or of the Ray cluster)",
                           low=0, high=MAX_WORKERS)
    address: str = setting("", "Ray cluster: 'auto', 'host:port', 'ray://host:port'; empty "
                               "starts one here")
    ship_package: bool = setting(False, "upload this tol package to the Ray workers "
                                        "(runtime_env) instead of theirs")

    def check(self) -> None:
        if self.engine == "local" and (self.address or self.ship_package):
            key = "address" if self.address else "ship_package"
            raise ConfigError(key, "is only used with engine = 'ray' (--executor ray)")
        if not self.address and self.workers > cpus():  # every worker a process here
            raise ConfigError("workers", f"must be at most {cpus()}, the CPUs of this machine "
                              f"(0: one per CPU), got {self.workers}")

    @property
    def processes(self) -> int:
        """How many local workers run at once."""
        return self.workers or cpus()


def cpus() -> int:
    """The CPUs this process may run on (its affinity, which a container may narrow)."""
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # pragma: no cover - not Linux
        return os.cpu_count() or 1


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
