"""``tol learn``: teach a body to walk with a learner of tol's or the user's own; every
trial is stored."""

from __future__ import annotations

import argparse
import shlex
import sys

from tol.cli.commands import help_of
from tol.cli.common import (
    add_accept_option,
    add_json_option,
    add_renamed,
    add_set_option,
    add_setting,
    configured,
    print_json,
    settings_given,
)
from tol.core.errors import InputError
from tol.core.places import DEFAULT_DATABASE
from tol.execution.base import ExecutionConfig
from tol.lab.settings_files import load_learning
from tol.learn.config import RunConfig

# The options that set the learning run's configuration, and the keys they set.
RUN_FLAGS = {"--learner": "learning.learner", "--budget": "learning.budget",
             "--duration": "learning.trial.duration", "--switch": "learning.bea.switch",
             "--switch-after": "learning.bea.switch_after", "--target-angle": "world.target_angle",
             "--seed": "seed"}
RENAMED_FLAGS = {"--algorithm": "--learner"}  # old name -> new, still read with a note


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("learn", help=help_of("learn"),
                       description="Learn CPG weights for the world's task with the "
                                   "Bayesian-Evolutionary Algorithm, its baselines or a "
                                   "learner of your own (--learner module:Class). Every "
                                   "trial is committed to the database as it completes; "
                                   "--resume continues an interrupted run.")
    p.add_argument("genome", nargs="?", metavar="GENOME",
                   help="genome file or a shipped genome's name (spider9; not needed with "
                        "--resume)")
    p.add_argument("--config", metavar="FILE.toml", default=None,
                   help="take the [learning] and [world] tables of an experiment or "
                        "comparison file; options given here override them")
    for flag, key in RUN_FLAGS.items():
        add_setting(p, flag, RunConfig, key, metavar=_METAVARS.get(flag))
    for old, new in RENAMED_FLAGS.items():
        add_renamed(p, old, new)
    add_set_option(p, "learning run", ("learning.", "world.", "seed", "body."))
    p.add_argument("--db", metavar="URL", default=None,
                   help=f"database URL or SQLite file (default {DEFAULT_DATABASE}, in the "
                        "working directory)")
    add_setting(p, "--workers", ExecutionConfig, "workers",
                help="threads that run a batch of trials (0: one per core)")
    p.add_argument("--resume", type=int, metavar="RUN_ID", default=None,
                   help="continue a stored run from its trials (with its stored settings: "
                        "the learning options are not used)")
    p.add_argument("--exact", action="store_true",
                   help="with --resume: refuse if this machine's package versions differ "
                        "from the run's")
    p.add_argument("-o", "--output", metavar="FILE.json", default=None,
                   help="also write the best controller as a replay file (genome, weights, the "
                        "trial's settings: tol simulate FILE scores it again)")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    add_json_option(p, "one JSON object at the end")
    add_accept_option(p)
    p.set_defaults(func=learn_command)


_METAVARS = {"--duration": "S", "--target-angle": "DEG", "--switch-after": "N",
             "--learner": "NAME"}


def learn_command(args: argparse.Namespace) -> int | None:
    from tol.learn.budget import RunInterrupted, learn_to_budget

    workers = configured(ExecutionConfig(), args, {"--workers": "workers"},
                         sets=False).processes
    cfg = None
    if args.resume is None:  # the settings first: they register the kinds of its [body]
        cfg = configured(load_learning(args.config), args, RUN_FLAGS)
    elif args.config or settings_given(args, RUN_FLAGS):
        raise InputError(f"--resume runs with the stored settings: drop "
                         f"{', '.join(sorted(settings_given(args, RUN_FLAGS))) or '--config'}")
    try:
        run_id, summary, ran = learn_to_budget(
            args.db, args.genome, cfg, args.resume, workers, args.exact, args.output,
            command="tol " + " ".join(shlex.quote(a) for a in sys.argv[1:]), quiet=args.quiet)
    except RunInterrupted as e:
        sys.stderr.write(f"interrupted: resume with tol learn --resume {e.run_id}"
                         f"{' --db ' + shlex.quote(args.db) if args.db else ''}\n")
        return 130
    if not ran:
        sys.stderr.write(f"run {run_id} is complete; nothing to do\n")
    if args.json:
        print_json(summary)
    else:
        print(f"run {run_id}: best fitness {summary['best_fitness']:.4f} after "
              f"{summary['evaluations']} evaluations in {summary['wall_seconds']:.1f} s "
              f"(learner {summary['learner_seconds']:.1f} s, simulation "
              f"{summary['simulation_seconds']:.1f} s)"
              + "".join(f", {k.replace('_', ' ')} {v:g}" for k, v in summary["record"].items()
                        if isinstance(v, int | float)))
    return None
