"""A study as one call, what ``tol study`` does and a notebook can do alike: check the
results folder, run (or continue) the repetitions or read the finished ones, write the
report."""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

from tol.core.places import writable_results
from tol.db.session import open_database
from tol.lab.study.config import Arm, StudyConfig
from tol.lab.study.report import write_report
from tol.lab.study.run import repetitions, run_study


def study(cfg: StudyConfig, arms: list[Arm], report_only: bool = False,
          replace_results: bool = False, log: Callable[[str], None] = print) -> dict[str, Any]:
    """Refuse, before hours of work, a results folder that holds committed results unless
    ``replace_results``; run every repetition not yet done (``report_only``: read the
    finished ones instead); write the table, figures and made.md, whose command is this
    call's. Returns the report."""
    writable_results(cfg.output, replace_results, "study.output in the study file")
    reps = repetitions(open_database(cfg.database, create=False), cfg, arms) if report_only \
        else run_study(cfg, arms, log)
    return write_report(cfg, arms, reps, "tol study" + (" --report-only" if report_only else "")
                        + (" --replace-results" if replace_results else ""))
