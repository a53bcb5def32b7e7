"""A grid of jobs run to the end across starts: a comparison's learning runs, a study's
experiments, a scenario's repetitions.

The caller knows what is stored: it hands over only the jobs still to run, marking those
that were stopped before (they go on from what they stored). Each job's end is logged
with the pace so far; a job that fails is logged and left for the next start, so one
failure does not end the others. Jobs run on an executor's workers (each job in a worker)
or, without one, here one after another, each announced as it starts.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Iterator
from dataclasses import dataclass
from typing import Any

from tol.core.progress import clock, time_left
from tol.core.text import counted
from tol.execution.base import Executor
from tol.execution.local import SerialExecutor


@dataclass(frozen=True)
class Job:
    """One cell of the grid: how the log names it, what the work is given, and whether it
    goes on from a stopped start."""

    label: str
    task: Any
    resumed: bool = False


def run_grid(jobs: list[Job], work: Callable[[Any], Any], log: Callable[[str], None],
             what: str, stored: int | None = None, executor: Executor | None = None,
             describe: Callable[[Any], str] | None = None, announce: bool = False
             ) -> list[tuple[Job, Any]]:
    """Run ``work(job.task)`` for every job; returns (job, result) for those that ended
    well, in the order they ended.

    ``what`` the jobs are (plural, for the first line); ``stored``: how many cells were
    done before (None: the grid is not resumable); ``describe``: a result's words for its
    line; ``announce``: say as each job starts (long jobs that log as they go, run here
    in turn).
    """
    resumed = sum(j.resumed for j in jobs)
    n = executor.workers if executor is not None else 0
    where = f" with {counted(n, 'worker')}" if executor is not None else ""
    if stored is None:
        log(f"{len(jobs)} {what} to run{where}")
    else:
        log(f"{stored} {what} stored, {len(jobs)} to run ({resumed} resumed){where}")
    if executor is None:
        results = _in_turn(jobs, work, log if announce else None)
    else:
        results = executor.map_unordered(work, [j.task for j in jobs])
    ended: list[tuple[Job, Any]] = []
    start = time.perf_counter()
    for k, (i, result) in enumerate(results, 1):
        elapsed = time.perf_counter() - start
        pace = (f"{k}/{len(jobs)}, {clock(elapsed)} so far, about "
                f"{clock(time_left(k, len(jobs) - k, elapsed))} left")
        job = jobs[i]
        if isinstance(result, BaseException):
            log(f"  {job.label} failed ({type(result).__name__}: {result}); it runs again "
                f"on the next start ({pace})")
        else:
            said = f": {describe(result)}" if describe is not None else ""
            log(f"  {job.label} done{said} ({pace})")
            ended.append((job, result))
    return ended


def _in_turn(jobs: list[Job], work: Callable[[Any], Any],
             announce: Callable[[str], None] | None) -> Iterator[tuple[int, Any]]:
    """The jobs here, one after another, each announced if asked (a job's own log comes
    under its line)."""
    serial = SerialExecutor()
    for i, job in enumerate(jobs):
        if announce is not None:
            announce(f"{job.label}: {'resuming' if job.resumed else 'starting'}")
        for _, result in serial.map_unordered(work, [job.task]):
            yield i, result
