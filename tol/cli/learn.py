"""``tol learn``: teach a body to walk with the BEA, BO or the EA; every trial is stored."""

from __future__ import annotations

import argparse
import math
import shlex
import sys

from tol.body import build_body
from tol.cli.common import print_json, read_genome
from tol.errors import InputError
from tol.genome.io import genome_to_dict


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("learn", help="learn a controller (BEA, BO or EA), storing every trial",
                       description="Learn CPG weights for directed locomotion with the "
                                   "Bayesian-Evolutionary Algorithm or its baselines. Every "
                                   "trial is committed to the database as it completes; "
                                   "--resume continues an interrupted run.")
    p.add_argument("genome", nargs="?", metavar="GENOME",
                   help="genome file or a name in genomes/ (not needed with --resume)")
    p.add_argument("--algorithm", choices=("bea", "bo", "ea"), default="bea")
    p.add_argument("--budget", type=int, default=1500, help="evaluations (default 1500)")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--db", metavar="URL", default=None,
                   help="database URL or SQLite file (default database/tol.db)")
    p.add_argument("--workers", type=int, default=2,
                   help="threads that run a batch of trials (default 2)")
    p.add_argument("--duration", type=float, default=60.0, metavar="S",
                   help="simulated seconds per trial (default 60)")
    p.add_argument("--target-angle", type=float, default=0.0, metavar="DEG",
                   help="direction to learn, degrees clockwise from the initial heading")
    p.add_argument("--switch", choices=("evaluations", "gain"), default="evaluations",
                   help="BEA switch rule (default: after --switch-after evaluations)")
    p.add_argument("--switch-after", type=int, default=300, metavar="N",
                   help="BEA: BO evaluations before the switch, the most in gain mode")
    p.add_argument("--resume", type=int, metavar="RUN_ID", default=None,
                   help="continue a stored run from its trials")
    p.add_argument("-o", "--output", metavar="FILE.json", default=None,
                   help="also write the best controller as a weights file")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    p.add_argument("--json", action="store_true", help="print one JSON object at the end")
    p.set_defaults(func=learn_command)


def learn_command(args: argparse.Namespace) -> int | None:
    from tol.db.session import open_database
    from tol.learn.bea import BEAConfig
    from tol.learn.loop import LearnConfig, learn
    from tol.learn.store import create_run, finish_run, load_run, run_sink, spent_seconds
    from tol.progress import Progress
    from tol.trial.config import TrialConfig

    if args.workers < 1:
        raise InputError("--workers must be at least 1")
    if args.resume is None:
        if args.genome is None:
            raise InputError("a GENOME is needed (or --resume RUN_ID)")
        if not (math.isfinite(args.duration) and args.duration > 0):
            raise InputError(f"--duration must be a positive number of seconds, "
                             f"got {args.duration}")
        if args.switch_after < 1:
            raise InputError("--switch-after must be at least 1")
        genome = read_genome(args.genome)
        body = build_body(genome)
        cfg = LearnConfig(args.algorithm, args.budget, args.seed,
                          TrialConfig(duration=args.duration, gamma_deg=args.target_angle),
                          BEAConfig(switch=args.switch, switch_after=args.switch_after))
        db = open_database(args.db)
        run_id = create_run(db, genome, cfg)
        history, switch_at, spent = [], None, (0.0, 0.0, 0.0)
    else:
        db = open_database(args.db, create=False)
        run, genome, cfg, history = load_run(db, args.resume)
        if args.genome is not None and genome_to_dict(read_genome(args.genome))["modules"] \
                != run.genome.graph["modules"]:
            raise InputError(f"run {args.resume} learned another genome")
        body = build_body(genome)
        run_id, switch_at = run.id, run.switch_at
        spent = spent_seconds(db, run_id)
    progress = Progress(cfg.budget, f"{cfg.algorithm} {body.name} run {run_id}",
                        enabled=not args.quiet)
    progress.update(len(history))
    try:
        outcome = learn(body, cfg, workers=args.workers, history=history, switch_at=switch_at,
                        sink=run_sink(db, run_id), progress=progress, spent=spent)
    except KeyboardInterrupt:
        progress.close()
        finish_run(db, run_id, None, "interrupted")
        sys.stderr.write(f"interrupted: resume with tol learn --resume {run_id}"
                         f"{' --db ' + args.db if args.db else ''}\n")
        return 130
    except BaseException as e:
        progress.close()
        finish_run(db, run_id, None, "failed", error=f"{type(e).__name__}: {e}")
        raise
    progress.close()
    finish_run(db, run_id, outcome, "done")
    summary = {"run_id": run_id, "robot": body.name, "algorithm": cfg.algorithm,
               "seed": cfg.seed, "budget": cfg.budget, **outcome.summary(),
               "optimizer_share": outcome.optimizer_seconds / max(outcome.wall_seconds, 1e-12),
               "database": db.url}
    if args.output:
        from tol.brain.weights import save_weights

        save_weights(args.output, outcome.best_weights, genome=body.name,
                     fitness=outcome.best_fitness, algorithm=cfg.algorithm, seed=cfg.seed,
                     budget=cfg.budget, run_id=run_id,
                     command="tol " + " ".join(shlex.quote(a) for a in sys.argv[1:]))
    if args.json:
        print_json(summary)
    else:
        print(f"run {run_id}: best fitness {outcome.best_fitness:.4f} after "
              f"{outcome.evaluations} evaluations in {outcome.wall_seconds:.1f} s "
              f"(optimiser {outcome.optimizer_seconds:.1f} s, simulation "
              f"{outcome.simulation_seconds:.1f} s)"
              + (f", switched to the EA at {outcome.switch_at}" if outcome.switch_at else ""))
    return None
