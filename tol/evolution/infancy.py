"""Infancy as a job: a newborn learns in a worker process and reports back.

The job and its result are plain data (picklable, and easy to ship to another machine);
the worker never touches the database: the main process stores the individual, its
learning run and its trials in one transaction when the result arrives.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np
from threadpoolctl import threadpool_limits

from tol.body.layout import build_body
from tol.core.settings import from_dict
from tol.execution.base import JOB_THREADS
from tol.genome.io import genome_from_dict
from tol.learn.config import RunConfig
from tol.learn.loop import Outcome, learn
from tol.learn.store import trial_fields


@dataclass(frozen=True)
class InfancyJob:
    key: str
    genome: dict[str, Any]  # genome_to_dict form
    learn: dict[str, Any]  # a RunConfig as plain data (to_dict), seed included
    initial: list[list[float]] | None = None  # inherited points, the learner's first samples


@dataclass
class InfancyResult:
    """A newborn's learning run as the main process stores it."""

    key: str
    outcome: Outcome
    trials: list[dict[str, Any]] = field(default_factory=list)  # trial_fields rows


def learn_newborn(job: InfancyJob) -> InfancyResult:
    """Learn one newborn's controller; deterministic for the job, whatever the process."""
    # BLAS summation order depends on its thread count: one thread everywhere keeps the
    # GP's arithmetic, and so the whole run, identical across executors.
    with threadpool_limits(limits=JOB_THREADS):
        cfg = from_dict(RunConfig, job.learn)  # first: it registers the kinds of [body]
        body = build_body(genome_from_dict(job.genome))
        trials: list[dict[str, Any]] = []
        initial = None if job.initial is None else np.atleast_2d(np.array(job.initial))
        outcome = learn(body, cfg, workers=1, initial=initial,
                        sink=lambda rows, _opt: trials.extend(trial_fields(r) for r in rows))
    return InfancyResult(job.key, outcome, trials)
