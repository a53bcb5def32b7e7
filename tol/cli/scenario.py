"""``tol scenario``: test a learned controller on a fixed target, a moving target, or
following a robot that follows a target. Controllers are never retuned."""

from __future__ import annotations

import argparse
import sys

from tol.body.camera import BETA_DEG
from tol.cli.body import add_world_options, world_of
from tol.cli.commands import help_of
from tol.cli.common import add_json_option, add_setting, configured, print_json
from tol.core.errors import InputError
from tol.core.places import DEFAULT_DATABASE
from tol.core.settings import choices
from tol.core.writing import FIGURE_SUFFIXES, VIDEO_SUFFIXES, output_file
from tol.scenario.config import Settings

# Options that set a scenario setting, and the settings they set.
FLAGS = {"--distance": "distance", "--reps": "reps", "--duration": "duration",
         "--seed": "seed", "--sensing": "sensing", "--camera-hz": "camera_hz"}


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("scenario", help=help_of("scenario"),
                       description="Run a learned controller, unchanged, in one of the "
                                   "paper's scenarios: 'fixed' (a red cylinder left, ahead or "
                                   "right), 'moving' (a wheeled robot that drives right, then "
                                   "left), 'double' (robot A follows a moving target, robot B "
                                   "follows robot A). Prints per-repetition metrics and their "
                                   "summary, stores the runs, and draws the paper's figure.")
    p.add_argument("scenario", choices=choices(Settings, "scenario"), help="which scenario")
    p.add_argument("--robot", required=True, metavar="GENOME",
                   help="the robot (robot A of double): a genome file or a seed robot's name")
    src = p.add_mutually_exclusive_group(required=True)
    src.add_argument("--weights", metavar="FILE", help="controller file (e.g. from tol learn -o)")
    src.add_argument("--run", type=int, metavar="RUN_ID", help="a stored learning run's best")
    add_setting(p, "--target", Settings, "target",
                choices=(*choices(Settings, "target"), "all"),
                help="fixed: the target's side ('all': each of them)")
    add_setting(p, "--distance", Settings, "distance", metavar="M")
    p.add_argument("--target-angle", type=float, default=None, metavar="DEG",
                   help=f"fixed: the target's bearing instead of a side (within "
                        f"+-{BETA_DEG})")
    p.add_argument("--follower", metavar="GENOME", default=None,
                   help="double: robot B (default: the same robot)")
    p.add_argument("--follower-weights", metavar="FILE", default=None,
                   help="double: robot B's controller file")
    for flag in ("--reps", "--duration", "--seed", "--sensing", "--camera-hz"):
        add_setting(p, flag, Settings, FLAGS[flag])
    p.add_argument("--db", metavar="URL", default=None,
                   help=f"where runs are stored (default {DEFAULT_DATABASE}, in the working "
                        "directory)")
    p.add_argument("--plot", metavar="OUT.png", default=None, type=output_file(*FIGURE_SUFFIXES),
                   help="draw the paper's figure of the runs")
    p.add_argument("--video", metavar="OUT.webm", default=None, help="film the first repetition",
                   type=output_file(*VIDEO_SUFFIXES))
    p.add_argument("--view", metavar="OUT.html", default=None, type=output_file(".html"),
                   help="write the first repetition's 3-D replay page (the target and a "
                        "second robot included; open it in a browser)")
    add_json_option(p)
    add_world_options(p)
    p.set_defaults(func=scenario_command)


def scenario_command(args: argparse.Namespace) -> None:
    from tol.db.session import open_database
    from tol.scenario.batch import brief, run_batch
    from tol.scenario.config import SIDES
    from tol.scenario.store import scenario_robots
    from tol.sim.world import check_flat

    check_flat(world_of(args), "a scenario")
    sides = list(SIDES) if args.target == "all" else [args.target]
    if args.target_angle is not None and args.target == "all":
        raise InputError("--target-angle names one target; do not combine it with --target all")
    given = {"scenario": args.scenario, "target_angle": args.target_angle}
    settings = [configured(Settings(), args, FLAGS, given | {"target": side} if side else given)
                for side in sides]
    robots = scenario_robots(args.scenario, args.robot, args.weights, args.db, args.run,
                             args.follower, args.follower_weights)

    def log(message: str) -> None:
        sys.stderr.write(message + "\n")

    result = run_batch(open_database(args.db), settings, robots, args.run, args.plot,
                       args.video, log, view=args.view)
    if args.json:
        print_json(result)
    else:
        for label, g in result["groups"].items():
            print(f"{label}: {brief(g['summary'])}")
        if "view" in result:
            print(f"wrote {result['view']}: the first repetition in 3-D; open it in a "
                  "browser")
