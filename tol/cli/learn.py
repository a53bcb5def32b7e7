"""``tol learn``: teach a body to walk with the BEA, BO or the EA; every trial is stored."""

from __future__ import annotations

import argparse
import shlex
import sys

from tol.body import build_body
from tol.cli.common import print_json, read_genome
from tol.db.session import genome_hash
from tol.errors import InputError
from tol.files import writable_output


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
                   help="continue a stored run from its trials (with its stored settings: "
                        "--algorithm, --budget, --seed and the trial options are not used)")
    p.add_argument("-o", "--output", metavar="FILE.json", default=None,
                   help="also write the best controller as a weights file")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    p.add_argument("--json", action="store_true", help="print one JSON object at the end")
    p.set_defaults(func=learn_command)


def learn_command(args: argparse.Namespace) -> int | None:
    from tol.db.session import open_database
    from tol.learn.bea import BEAConfig
    from tol.learn.loop import LearnConfig
    from tol.learn.store import continue_run, create_run, load_run
    from tol.progress import Progress
    from tol.trial.config import TrialConfig

    if args.workers < 1:
        raise InputError("--workers must be at least 1")
    if args.output:
        writable_output(args.output)
    if args.resume is None:
        if args.genome is None:
            raise InputError("a GENOME is needed (or --resume RUN_ID)")
        genome = read_genome(args.genome)
        build_body(genome)
        cfg = LearnConfig(args.algorithm, args.budget, args.seed,
                          TrialConfig(duration=args.duration, gamma_deg=args.target_angle),
                          BEAConfig(switch=args.switch, switch_after=args.switch_after))
        db = open_database(args.db)
        run_id = create_run(db, genome, cfg)
    else:
        db = open_database(args.db, create=False)
        run, genome, cfg, history = load_run(db, args.resume)
        if args.genome is not None and genome_hash(read_genome(args.genome)) != run.genome.hash:
            raise InputError(f"run {args.resume} learned another genome")
        run_id = run.id
    name = str(genome.graph.get("name", "robot"))
    if args.resume is not None and run.status == "done" and len(history) >= cfg.budget:
        sys.stderr.write(f"run {run_id} is complete; nothing to do\n")
        summary = stored_summary(db, run_id)
    else:
        progress = Progress(cfg.budget, f"{cfg.algorithm} {name} run {run_id}",
                            enabled=not args.quiet)
        try:
            continue_run(db, run_id, args.workers, progress)
        except KeyboardInterrupt:
            progress.close()
            sys.stderr.write(f"interrupted: resume with tol learn --resume {run_id}"
                             f"{' --db ' + args.db if args.db else ''}\n")
            return 130
        finally:
            progress.close()
        summary = stored_summary(db, run_id)
    if args.output:
        from tol.brain.weights import save_weights

        save_weights(args.output, summary["best_weights"], genome=name,
                     fitness=summary["best_fitness"], algorithm=cfg.algorithm, seed=cfg.seed,
                     budget=cfg.budget, run_id=run_id,
                     command="tol " + " ".join(shlex.quote(a) for a in sys.argv[1:]))
    if args.json:
        print_json(summary)
    else:
        print(f"run {run_id}: best fitness {summary['best_fitness']:.4f} after "
              f"{summary['evaluations']} evaluations in {summary['wall_seconds']:.1f} s "
              f"(optimiser {summary['optimizer_seconds']:.1f} s, simulation "
              f"{summary['simulation_seconds']:.1f} s)"
              + (f", switched to the EA at {summary['switch_at']}"
                 if summary["switch_at"] else ""))
    return None


def stored_summary(db, run_id: int) -> dict:
    """What ``tol learn --json`` prints, read back from the run's row."""
    from tol.db.models import LearningRun

    with db.session() as s:
        run = s.get(LearningRun, run_id)
        return {"run_id": run.id, "robot": run.robot, "algorithm": run.algorithm,
                "seed": run.seed, "budget": run.budget, "status": run.status,
                "best_fitness": run.best_fitness, "best_weights": run.best_weights,
                "evaluations": run.evaluations, "wall_seconds": run.wall_seconds,
                "optimizer_seconds": run.optimizer_seconds,
                "simulation_seconds": run.simulation_seconds, "switch_at": run.switch_at,
                "optimizer_share": run.optimizer_seconds / max(run.wall_seconds, 1e-12),
                "database": db.url}
