"""Learners that fail on purpose, for the fault-tolerance tests (module level: picklable)."""

from __future__ import annotations

import os
from pathlib import Path

from tol.evolution.infancy import InfancyJob, InfancyResult, learn_newborn


def crash_once(job: InfancyJob) -> InfancyResult:
    """Kill the worker process the first time it meets g1-i0 (a crashed worker)."""
    marker = Path(os.environ["TOL_TEST_MARKER"])
    if job.key == "g1-i0" and not marker.exists():
        marker.write_text("crashed")
        os._exit(1)
    return learn_newborn(job)


def always_fails(job: InfancyJob) -> InfancyResult:
    """g1-i1 can never learn (say, its trials always break)."""
    if job.key == "g1-i1":
        raise RuntimeError("the simulator refused this body")
    return learn_newborn(job)
