"""``tol compare``: BEA against BO and the EA, as in the paper."""

from __future__ import annotations

import argparse
import sys

from tol.cli.common import (
    EXECUTION_FLAGS,
    add_accept_option,
    add_execution_options,
    add_json_option,
    add_power_option,
    add_replace_results_option,
    add_set_option,
    configured,
    interrupted,
    power_line,
    print_json,
)
from tol.core.places import writable_results
from tol.lab.comparison.config import ComparisonConfig

FLAGS = EXECUTION_FLAGS


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("compare", help="compare learners over robots and seeds",
                       description="Run (or continue) the comparison of learners a comparison "
                                   "file names (the paper's: the BEA, BO, the ES and CMA-ES) "
                                   "and write its table (Markdown, CSV), rank tests and one "
                                   "figure per robot.")
    p.add_argument("experiment", metavar="COMPARISON.toml",
                   help="a comparison file, or a shipped one's name (bea_vs_bo_vs_ea)")
    add_execution_options(p, ComparisonConfig)
    add_set_option(p, "comparison", ("compare.", "learning.", "world.", "execution."))
    p.add_argument("--report-only", action="store_true",
                   help="only write the report from the runs already stored")
    add_json_option(p, "the table")
    add_accept_option(p)
    add_replace_results_option(p)
    add_power_option(p)
    p.set_defaults(func=compare)


def compare(args: argparse.Namespace) -> int | None:
    from tol.db.session import open_database
    from tol.lab.comparison.config import load_comparison
    from tol.lab.comparison.report import report
    from tol.lab.comparison.run import completed_runs, run_comparison

    if args.power is not None:
        print(power_line(args.power))
        return None
    cmp = configured(load_comparison(args.experiment), args, FLAGS)
    writable_results(cmp.output, args.replace_results)  # before hours of work

    def log(message: str) -> None:
        sys.stderr.write(message + "\n")

    if args.report_only:
        runs = completed_runs(open_database(cmp.compare.db, create=False), cmp)
    else:
        try:
            runs = run_comparison(cmp, log)
        except KeyboardInterrupt:
            return interrupted()
    out = report(cmp, runs, "tol compare" + (" --report-only" if args.report_only else "")
                   + (" --replace-results" if args.replace_results else ""))
    if args.json:
        print_json(out)
    else:
        sys.stdout.write((cmp.output / "table.md").read_text())
        print(f"figures: {', '.join(str(p) for p in sorted(cmp.output.glob('*.png')))}")
    c = cmp.compare
    missing = len(c.robots) * len(c.algorithms) * len(c.seeds) - len(runs)
    if missing and not args.report_only:  # their failures are logged above
        sys.stderr.write(f"tol: {missing} runs did not finish; the next start resumes them\n")
        return 1
    return None
