"""``tol compare``: learners against each other over robots and seeds, as in the paper."""

from __future__ import annotations

import argparse
import sys

from tol.cli.commands import help_of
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
from tol.lab.comparison.config import ComparisonConfig

FLAGS = EXECUTION_FLAGS


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("compare", help=help_of("compare"),
                       description="Run (or continue) the comparison of learners a comparison "
                                   "file names (the shipped bea_vs_bo_vs_ea is the paper's) "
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
    from tol.lab.comparison.config import load_comparison
    from tol.lab.comparison.job import compare as run_or_report

    if args.power is not None:
        print(power_line(args.power))
        return None
    cmp = configured(load_comparison(args.experiment), args, FLAGS)
    try:
        out, missing = run_or_report(cmp, args.report_only, args.replace_results,
                                     lambda message: sys.stderr.write(message + "\n"))
    except KeyboardInterrupt:
        return interrupted()
    if args.json:
        print_json(out)
    else:
        sys.stdout.write((cmp.output / "table.md").read_text())
        print(f"figures: {', '.join(str(p) for p in sorted(cmp.output.glob('*.png')))}")
    if missing:  # their failures are logged above
        sys.stderr.write(f"tol: {missing} runs did not finish; the next start resumes them\n")
        return 1
    return None
