"""``tol report``: an experiment as a static web page."""

from __future__ import annotations

import argparse
import sys

from tol.cli.commands import help_of
from tol.cli.common import add_database, add_experiment_option
from tol.lab.analysis import BEST_N


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("report", help=help_of("report"),
                       description="Write DIR/index.html and its files for an experiment: "
                                   "settings, fitness and diversity per generation, the best "
                                   "bodies with their 3-D replays, the champion's ancestry, "
                                   "learning curve and (--video) gait video, and the "
                                   "commands that replay the best. Open it in a browser; no "
                                   "server needed.")
    add_database(p)
    p.add_argument("-o", "--output", metavar="DIR", required=True,
                   help="the folder to write (replaced whole; a file of yours in it is never "
                        "lost)")
    add_experiment_option(p)
    p.add_argument("-n", type=int, default=BEST_N, help=f"best individuals shown "
                                                        f"(default {BEST_N})")
    p.add_argument("--video", action="store_true",
                   help="film the champion's gait too (gait.webm: minutes for a 60-s trial; "
                        "every best body has its 3-D replay page without it)")
    p.set_defaults(func=report_command)


def report_command(args: argparse.Namespace) -> None:
    from tol.core.errors import InputError
    from tol.lab.analysis.report import write_report
    from tol.learn.store import open_results

    if args.n < 1:
        raise InputError("-n must be at least 1")

    def log(message: str) -> None:
        sys.stderr.write(message + "\n")
        sys.stderr.flush()

    page = write_report(open_results(args.db), args.output, args.experiment, args.n, log,
                        video=args.video)
    print(f"wrote {page}")
