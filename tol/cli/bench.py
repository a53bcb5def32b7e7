"""``tol bench``: measure trial speed, parallel throughput and physics fidelity."""

from __future__ import annotations

import argparse
import sys

from tol.cli.commands import help_of
from tol.cli.common import add_json_option, add_setting, configured, print_json
from tol.genome.names import SEED_ROBOTS
from tol.lab.bench import CONTROLLERS, PER_RUN, REPS
from tol.sim.physics import REFERENCE_PHYSICS
from tol.trial.config import TrialConfig


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("bench", help=help_of("bench"),
                       description="Measure, for each robot: the median wall time of a trial "
                                   "on one core, the same physics steps bare in C, their "
                                   "ratio, trials per second with 1 and 2 workers, and the "
                                   f"Spearman correlation of {CONTROLLERS} random "
                                   "controllers' fitness against the fine reference "
                                   f"({REFERENCE_PHYSICS.timestep:g} s, "
                                   f"{REFERENCE_PHYSICS.integrator}). It prints an estimate "
                                   "before it starts.")
    p.add_argument("genomes", nargs="*", metavar="GENOME",
                   help=f"robots to measure (default: {' '.join(SEED_ROBOTS)})")
    add_setting(p, "--duration", TrialConfig, "duration", metavar="S")
    p.add_argument("--reps", type=int, default=REPS,
                   help=f"trials timed per robot, for the median (default {REPS})")
    p.add_argument("--no-fidelity", action="store_true",
                   help="skip the fidelity measurement (the slow part)")
    p.add_argument("--learned", metavar="DB", default=None,
                   help="also rank the gaits the learning runs of this database found "
                        f"({PER_RUN} trials of each run, over its range of fitness) against the "
                        "reference: the fidelity that matters for learning")
    add_json_option(p)
    p.set_defaults(func=bench)


def bench(args: argparse.Namespace) -> None:
    from tol.lab.bench import run_bench

    config = configured(TrialConfig(), args, {"--duration": "duration"})
    result = run_bench(args.genomes or SEED_ROBOTS, config, with_fidelity=not args.no_fidelity,
                       reps=args.reps, learned=args.learned,
                       log=lambda line: sys.stderr.write(line + "\n"))
    if args.json:
        print_json(result)
        return
    m = result["machine"]
    print(f"{m['cpu']}, {m['cores']} cores, MuJoCo {m['mujoco']}; "
          f"{config.duration:g}-s trials")
    for name, r in result["robots"].items():
        line = (f"{name:<8} trial {r['trial_seconds']:.3f} s, bare physics "
                f"{r['bare_physics_seconds']:.3f} s, overhead {100 * r['overhead']:+.1f} %, "
                f"{r['trials_per_second_1_worker']:.2f} trials/s on 1 worker, "
                f"{r['trials_per_second_2_workers']:.2f} on 2 "
                f"({r['speedup_2_workers']:.2f}x)")
        if "fidelity" in r:
            line += f", Spearman {r['fidelity']['spearman']:.3f} (random controllers)"
        if r.get("fidelity_learned"):
            f = r["fidelity_learned"]
            line += (f", {f['spearman']:.3f} on {f['controllers']} learned gaits (largest rank "
                     f"change {f['largest_rank_change']})")
        elif "fidelity_learned" in r:
            line += ", too few learned gaits of it in the database"
        print(line)
