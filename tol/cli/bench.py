"""``tol bench``: measure trial speed, parallel throughput and physics fidelity."""

from __future__ import annotations

import argparse

from tol.body import build_body
from tol.cli.common import print_json, read_genome
from tol.errors import InputError

SEEDS = ("spider9", "gecko7", "babyA")


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("bench", help="measure trial speed and physics fidelity",
                       description="Measure, for each robot: the median wall time of a trial "
                                   "on one core, the same physics steps bare in C, their "
                                   "ratio, trials per second with 1 and 2 workers, and the "
                                   "Spearman correlation of 20 random controllers' fitness "
                                   "against the fine reference (0.001 s, RK4).")
    p.add_argument("genomes", nargs="*", metavar="GENOME",
                   help="robots to measure (default: spider9 gecko7 babyA)")
    p.add_argument("--duration", type=float, default=60.0, metavar="S")
    p.add_argument("--reps", type=int, default=9, help="trials timed per robot (median)")
    p.add_argument("--no-fidelity", action="store_true",
                   help="skip the fidelity measurement (the slow part)")
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.set_defaults(func=bench)


def bench(args: argparse.Namespace) -> None:
    from tol.bench import run_bench
    from tol.trial.config import TrialConfig

    if not args.duration > 0 or args.reps < 1:
        raise InputError("--duration and --reps must be positive")
    names = args.genomes or list(SEEDS)
    bodies = {}
    for name in names:
        body = build_body(read_genome(name))
        bodies[body.name] = body
    result = run_bench(bodies, TrialConfig(duration=args.duration),
                       with_fidelity=not args.no_fidelity, reps=args.reps)
    if args.json:
        print_json(result)
        return
    m = result["machine"]
    print(f"{m['cpu']}, {m['cores']} cores, MuJoCo {m['mujoco']}; "
          f"{args.duration:g}-s trials")
    for name, r in result["robots"].items():
        line = (f"{name:<8} trial {r['trial_seconds']:.3f} s, bare physics "
                f"{r['bare_physics_seconds']:.3f} s, overhead {100 * r['overhead']:+.1f} %, "
                f"{r['trials_per_second_1_worker']:.2f} trials/s on 1 worker, "
                f"{r['trials_per_second_2_workers']:.2f} on 2 "
                f"({r['speedup_2_workers']:.2f}x)")
        if "fidelity" in r:
            line += f", Spearman {r['fidelity']['spearman']:.3f}"
        print(line)
