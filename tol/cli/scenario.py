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
    from tol.body import build_body
    from tol.brain.cpg import CPGNetwork
    from tol.brain.weights import load_weights
    from tol.scenario.run import Controller

    body = build_body(read_genome(genome_arg))
    n = CPGNetwork.from_body(body).n_params
    if weights is not None:
        return Controller(body, load_weights(weights, n)), None
    from tol.db.session import open_database
    from tol.learn.store import load_run

    stored, _, _, _ = load_run(open_database(db_url, create=False), run)
    if stored.best_weights is None:
        raise InputError(f"learning run {run} has no weights yet")
    if len(stored.best_weights) != n:
        raise InputError(f"learning run {run} learned {len(stored.best_weights)} weights, "
                         f"but {body.name}'s brain takes {n}")
    import numpy as np

    return Controller(body, np.array(stored.best_weights)), run


def scenario_command(args: argparse.Namespace) -> None:
    from tol.db.session import open_database
    from tol.scenario.plot import draw
    from tol.scenario.run import SCENARIOS, SIDES, Settings, run_repetition, summarise
    from tol.scenario.store import store_repetition

    if args.scenario not in SCENARIOS:
        raise InputError(f"unknown scenario {args.scenario!r} (choose from "
                         f"{', '.join(SCENARIOS)})")
    sides = list(SIDES) if args.target == "all" else [args.target]
    if args.target_angle is not None and args.target == "all":
        raise InputError("--target-angle names one target; do not combine it with --target all")
    settings = [Settings(args.scenario, args.sensing, args.duration, args.reps, args.seed,
                         side, args.target_angle, args.distance) for side in sides]
    robot, run_id = _controller(args.robot, args.weights, args.run, args.db)
    robots = [robot]
    if args.scenario == "double":
        if args.follower is None and args.follower_weights is None:
            robots.append(robot)
        else:
            if args.follower_weights is None:
                raise InputError("--follower needs --follower-weights")
            robots.append(_controller(args.follower or args.robot, args.follower_weights,
                                      None, None)[0])
    db = open_database(args.db)
    result = {"scenario": args.scenario, "robot": robot.body.name, "sensing": args.sensing,
              "robots": [r.body.name for r in robots], "groups": {}}
    groups = {}
    for s in settings:
        reps = []
        for i in range(s.reps):
            first = s is settings[0] and i == 0
            rep = run_repetition(s, robots, i, video=args.video if first else None)
            store_repetition(db, s, robot, rep, run_id)
            reps.append(rep)
            sys.stderr.write(f"{args.scenario} {s.target if args.scenario == 'fixed' else ''} "
                             f"repetition {i}: {_short(rep.metrics)}\n")
        label = s.target if args.scenario == "fixed" else ""
        groups[label] = reps
        result["groups"][label or args.scenario] = {
            "settings": s.to_dict(), "repetitions": [r.metrics for r in reps],
            "summary": summarise(reps)}
    if args.plot:
        names = " -> ".join(r.body.name for r in robots)
        title = {"fixed": f"{robot.body.name}: fixed target ({args.sensing})",
                 "moving": f"{robot.body.name} follows a wheeled robot ({args.sensing})",
                 "double": f"{names} follow a moving target ({args.sensing})"}[args.scenario]
        draw(args.plot, args.scenario, title, groups, settings[0].reach)
        result["plot"] = args.plot
    if args.video:
        result["video"] = args.video
    if args.json:
        print_json(result)
    else:
        for label, g in result["groups"].items():
            print(f"{label}: {_short(g['summary'])}")


def _short(metrics: dict) -> str:
    keys = ("reached", "reached_fraction", "time_to_reach", "time_to_reach_mean",
            "final_distance", "final_distance_mean", "mean_distance", "mean_distance_mean",
            "max_distance", "follower_mean_distance", "follower_mean_distance_mean",
            "follower_max_distance")
    parts = []
    for k in keys:
        if k in metrics and metrics[k] is not None:
            v = metrics[k]
            parts.append(f"{k} {v:.2f}" if isinstance(v, float) else f"{k} {v}")
    return ", ".join(parts)
