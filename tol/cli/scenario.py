"""``tol scenario``: test a learned controller on a fixed target, a moving target, or
following a robot that follows a target. Controllers are never retuned."""

from __future__ import annotations

import argparse
import sys

from tol.cli.common import print_json, read_genome
from tol.errors import InputError


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("scenario", help="the paper's test scenarios for a learned controller",
                       description="Run a learned controller, unchanged, in one of the "
                                   "paper's scenarios: 'fixed' (a red cylinder left, ahead or "
                                   "right), 'moving' (a wheeled robot that drives right, then "
                                   "left), 'double' (robot A follows a moving target, robot B "
                                   "follows robot A). Prints per-repetition metrics and their "
                                   "summary, stores the runs, and draws the paper's figure.")
    p.add_argument("scenario", metavar="fixed|moving|double")
    p.add_argument("--robot", required=True, metavar="GENOME")
    src = p.add_mutually_exclusive_group(required=True)
    src.add_argument("--weights", metavar="FILE", help="controller file (e.g. from tol learn -o)")
    src.add_argument("--run", type=int, metavar="RUN_ID", help="a stored learning run's best")
    p.add_argument("--target", default="ahead", metavar="left|ahead|right|all",
                   help="fixed: the target's side (default ahead; all = the three)")
    p.add_argument("--distance", type=float, default=1.0, help="fixed: metres to the target")
    p.add_argument("--target-angle", type=float, default=None, metavar="DEG",
                   help="fixed: the target's bearing instead of a side (within +-31.1)")
    p.add_argument("--follower", metavar="GENOME", default=None,
                   help="double: robot B (default: the same robot)")
    p.add_argument("--follower-weights", metavar="FILE", default=None)
    p.add_argument("--reps", type=int, default=5)
    p.add_argument("--duration", type=float, default=90.0, metavar="S")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--sensing", default="oracle", metavar="camera|oracle",
                   help="camera: render and detect, as on the robot; oracle: the "
                        "simulator's angle (default)")
    p.add_argument("--db", metavar="URL", default=None,
                   help="where runs are stored (default database/tol.db)")
    p.add_argument("--plot", metavar="OUT.png", default=None)
    p.add_argument("--video", metavar="OUT.mp4", default=None, help="film the first repetition")
    p.add_argument("--json", action="store_true")
    p.set_defaults(func=scenario_command)


def _controller(genome_arg: str, weights: str | None, run: int | None, db_url: str | None):
    """The robot named on the command line, with the weights of a file or a stored run."""
    from tol.body import build_body
    from tol.brain.cpg import CPGNetwork
    from tol.brain.weights import load_weights
    from tol.scenario.run import Controller

    body = build_body(read_genome(genome_arg))
    if weights is not None:
        return Controller(body, load_weights(weights, CPGNetwork.from_body(body).n_params))
    from tol.db.session import open_database
    from tol.scenario.store import stored_controller

    return stored_controller(open_database(db_url, create=False), body, run)


def scenario_command(args: argparse.Namespace) -> None:
    from tol.db.session import open_database
    from tol.scenario.run import SIDES, Settings
    from tol.scenario.study import brief, run_study

    sides = list(SIDES) if args.target == "all" else [args.target]
    if args.target_angle is not None and args.target == "all":
        raise InputError("--target-angle names one target; do not combine it with --target all")
    settings = [Settings(args.scenario, args.sensing, args.duration, args.reps, args.seed,
                         side, args.target_angle, args.distance) for side in sides]
    robot = _controller(args.robot, args.weights, args.run, args.db)
    robots = [robot]
    if args.scenario == "double":
        if args.follower is None and args.follower_weights is None:
            robots.append(robot)
        else:
            if args.follower_weights is None:
                raise InputError("--follower needs --follower-weights")
            robots.append(_controller(args.follower or args.robot, args.follower_weights,
                                      None, None))

    def log(message: str) -> None:
        sys.stderr.write(message + "\n")

    result = run_study(open_database(args.db), settings, robots, args.run, args.plot,
                       args.video, log)
    if args.json:
        print_json(result)
    else:
        for label, g in result["groups"].items():
            print(f"{label}: {brief(g['summary'])}")
