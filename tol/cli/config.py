"""``tol config``: an experiment file as it will run, or the template of one."""

from __future__ import annotations

import argparse
import sys


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("config", help="print an experiment file resolved, or the template",
                       description="Print the experiment as TOML with every default filled "
                                   "in (feeding the output back in prints the same), or with "
                                   "--defaults the default experiment with a comment on each "
                                   "key.")
    what = p.add_mutually_exclusive_group(required=True)
    what.add_argument("experiment", nargs="?", metavar="EXPERIMENT.toml",
                      help="the file to check and print with every default filled in")
    what.add_argument("--defaults", action="store_true",
                      help="the default experiment, commented: the template to copy")
    p.set_defaults(func=config_command)


def config_command(args: argparse.Namespace) -> None:
    from tol.config import to_toml
    from tol.evolution.experiment import experiment_template, load_experiment

    text = experiment_template() if args.defaults else to_toml(load_experiment(args.experiment))
    sys.stdout.write(text)
