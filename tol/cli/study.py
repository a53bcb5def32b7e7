"""``tol study``: experiment files as arms, each repeated over seeds, compared."""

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
    configured,
    interrupted,
    power_line,
    print_json,
)
from tol.lab.study.config import StudyConfig

FLAGS = EXECUTION_FLAGS


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("study", help=help_of("study"),
                       description="Run (or continue) every experiment file of a study "
                                   "for every seed, then write a table and figures per "
                                   "generation: best and mean fitness, the learning delta, "
                                   "body traits, with bands over the seeds.")
    p.add_argument("study", metavar="STUDY.toml",
                   help="a study file, or a shipped one's name (terrain)")
    add_execution_options(p, StudyConfig)
    p.add_argument("--report-only", action="store_true",
                   help="only write the report from the repetitions already stored")
    add_json_option(p, "the rows")
    add_accept_option(p)
    add_replace_results_option(p)
    add_power_option(p)
    p.set_defaults(func=study_command, takes_settings=True)  # its arms' (TOL_SET)


def study_command(args: argparse.Namespace) -> int | None:
    from tol.lab.study.config import load_study
    from tol.lab.study.job import study

    if args.power is not None:
        print(power_line(args.power))
        return None
    cfg, arms = load_study(args.study)
    cfg = configured(cfg, args, FLAGS)
    try:
        out = study(cfg, arms, args.report_only, args.replace_results,
                    lambda message: sys.stderr.write(message + "\n"))
    except KeyboardInterrupt:
        return interrupted()
    if args.json:
        print_json(out)
    else:
        sys.stdout.write((cfg.output / "table.md").read_text())
