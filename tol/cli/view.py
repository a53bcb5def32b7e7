"""``tol view``: watch a trial in 3-D."""

from __future__ import annotations

import argparse
import shlex
import sys

from tol.cli.commands import help_of
from tol.cli.common import add_accept_option
from tol.cli.trial import add_controller_args, controller
from tol.core.errors import InputError
from tol.core.writing import output_file
from tol.view import DEFAULT_FPS, MAX_FPS


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "view", help=help_of("view"),
        description="Replay a controller's trial (the very rollout that was scored) and "
                    "watch it: in MuJoCo's viewer where there is a display (R starts it "
                    "again), else, or with --html, as a self-contained 3-D page that plays, "
                    "pauses, scrubs and orbits in any browser, offline. GENOME is what "
                    "tol simulate takes; with --run or --individual it is a database.")
    add_controller_args(p)
    stored = p.add_mutually_exclusive_group()
    stored.add_argument("--run", type=int, metavar="ID",
                        help="GENOME is a database: watch this learning run's best controller "
                             "(a comparison's, a study's, tol learn --db's)")
    stored.add_argument("--individual", metavar="KEY",
                        help="GENOME is a database: watch this individual of an experiment "
                             "(g3-i7, or its id)")
    p.add_argument("--experiment", type=int, default=None,
                   help="with --individual KEY: the experiment (default: the latest)")
    p.add_argument("--html", metavar="OUT.html", type=output_file(".html"), default=None,
                   help="write the 3-D replay page here instead of opening the viewer "
                        "(without a display: NAME.view.html in the working folder)")
    p.add_argument("--fps", type=float, default=DEFAULT_FPS,
                   help=f"frames a second the page records (default {DEFAULT_FPS:g}, at most "
                        f"{MAX_FPS:g}; rounded to whole physics steps, the page says to what)")
    add_accept_option(p)
    p.set_defaults(func=view_command)


def watched_of(args: argparse.Namespace):
    """What the arguments name: a controller file or genome, or a stored run."""
    from tol.view.stored import Watched, stored_watched

    if args.run is None and args.individual is None:
        c = controller(args)
        return Watched(c.body, c.params, c.run, c.stored, c.body.name)
    if args.weights is not None or args.seed is not None or args.config is not None:
        raise InputError("--run and --individual watch a stored controller: --weights, "
                         "--seed and --config do not apply")
    return stored_watched(args.genome, args.run, args.individual, args.experiment)


def view_command(args: argparse.Namespace) -> None:
    from tol.view.show import view

    watched = watched_of(args)
    command = shlex.join(["tol", *sys.argv[1:]]) if sys.argv[1:2] == ["view"] else None
    shown = view(watched, args.html, args.fps, command)
    stored = "" if shown.stored is None else f" (stored {shown.stored:.4f})"
    fitness = f"failed: {shown.failure}" if shown.failure else \
        f"fitness {shown.replayed:.4f}{stored}"
    if shown.page is None:
        print(f"{watched.name}: {fitness}")
    else:
        why = "" if args.html is not None else "no display here, so "
        print(f"{why}wrote {shown.page}: {watched.name}, {fitness}; open it in a browser")
