"""``tol config``: an experiment file as it will run, or the template of one."""

from __future__ import annotations

import argparse
import sys

from tol.cli.commands import help_of
from tol.lab.settings_files import FILE_KINDS, resolved, template


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("config", help=help_of("config"),
                       description="Print an experiment, comparison or study file as TOML "
                                   "with every default filled in (feeding the output back in "
                                   "prints the same), or with --defaults the default file of "
                                   "a kind with a comment on each key.")
    what = p.add_mutually_exclusive_group(required=True)
    what.add_argument("file", nargs="?", metavar="FILE.toml",
                      help="the file to check and print with every default filled in (its "
                           "kind from its tables: [compare] a comparison, [study] a study, "
                           "else an experiment)")
    kinds = tuple(FILE_KINDS)
    what.add_argument("--defaults", nargs="?", const=kinds[0], choices=kinds,
                      metavar="KIND", help="the default file of a kind, commented: the "
                      f"template to copy ({', '.join(kinds)}; default {kinds[0]})")
    p.set_defaults(func=config_command, takes_settings=True)  # shows what TOL_SET makes


def config_command(args: argparse.Namespace) -> None:
    sys.stdout.write(template(args.defaults) if args.defaults else resolved(args.file))
