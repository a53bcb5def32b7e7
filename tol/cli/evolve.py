"""``tol evolve``: the main job, generations of bodies and brains."""

from __future__ import annotations

import argparse
import sys

from tol.cli.commands import help_of
from tol.cli.common import (
    EXECUTION_FLAGS,
    add_accept_option,
    add_execution_options,
    add_json_option,
    add_set_option,
    add_setting,
    configured,
    interrupted,
    print_json,
)
from tol.evolution.experiment import ExperimentConfig

# Options that override a key of the experiment file (--population sets two).
FLAGS = {"--generations": "generations", "--mode": "selection.mode", "--budget": "learning.budget",
         "--seed": "seed", "--db": "db", **EXECUTION_FLAGS}


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("evolve", help=help_of("evolve"),
                       description="Evolve bodies and brains: every newborn learns to walk "
                                   "(BEA by default), the fittest mate. Everything goes to "
                                   "the lineage database; --resume continues a killed run.")
    p.add_argument("experiment", metavar="EXPERIMENT.toml",
                   help="an experiment file, or a shipped one's name (quick)")
    add_setting(p, "--population", ExperimentConfig, "population.size", from_file=True,
                type=int, help="population size and newborns per generation")
    for flag, key in FLAGS.items():
        if flag not in EXECUTION_FLAGS:
            add_setting(p, flag, ExperimentConfig, key, from_file=True,
                        metavar="URL" if flag == "--db" else None)
    add_execution_options(p, ExperimentConfig)
    add_set_option(p, "experiment")
    p.add_argument("--resume", action="store_true",
                   help="continue the latest experiment of this name in the database")
    p.add_argument("--exact", action="store_true",
                   help="with --resume: refuse if this machine's package versions (tol, "
                        "MuJoCo, NumPy, SciPy, scikit-learn, pycma) differ from the run's")
    p.add_argument("--quiet", action="store_true", help="only the final summary")
    add_json_option(p, "the summary")
    add_accept_option(p)
    p.set_defaults(func=evolve_command)


def evolve_command(args: argparse.Namespace) -> int | None:
    from tol.evolution.experiment import load_experiment
    from tol.evolution.loop import run_experiment
    from tol.lab.analysis.generations import format_summary
    from tol.lab.analysis.queries import summary

    offspring = {} if args.population is None else {"population.offspring": args.population}
    exp = configured(load_experiment(args.experiment), args,
                     {"--population": "population.size", **FLAGS}, offspring)

    def log(message: str) -> None:
        if not args.quiet:
            sys.stderr.write(message + "\n")
            sys.stderr.flush()

    try:
        db, exp_id = run_experiment(exp, resume=args.resume, log=log, exact=args.exact)
    except KeyboardInterrupt:
        return interrupted("--resume")
    result = summary(db, exp_id)
    if args.json:
        print_json(result)
    else:
        print(format_summary(result))
    return None
