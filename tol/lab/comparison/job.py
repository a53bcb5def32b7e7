"""A comparison as one call, what ``tol compare`` does and a notebook can do alike: check
the results folder, run (or continue) the runs or read the finished ones, write the
report."""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

from tol.core.places import writable_results
from tol.db.session import open_database
from tol.lab.comparison.config import ComparisonConfig
from tol.lab.comparison.report import report
from tol.lab.comparison.run import completed_runs, run_comparison


def compare(cmp: ComparisonConfig, report_only: bool = False, replace_results: bool = False,
            log: Callable[[str], None] = print) -> tuple[dict[str, Any], int]:
    """Refuse, before hours of work, a results folder that holds committed results unless
    ``replace_results``; run every run not yet done (``report_only``: read the finished
    ones instead); write the table, figures and made.md, whose command is this call's.
    Returns the report and how many runs did not finish (their failures were logged)."""
    writable_results(cmp.output, replace_results)
    runs = completed_runs(open_database(cmp.compare.db, create=False), cmp) if report_only \
        else run_comparison(cmp, log)
    out = report(cmp, runs, "tol compare" + (" --report-only" if report_only else "")
                 + (" --replace-results" if replace_results else ""))
    c = cmp.compare
    return out, 0 if report_only else len(c.robots) * len(c.learners) * len(c.seeds) - len(runs)
