"""``tol simulate`` and ``tol render``: run one trial of a controller."""

from __future__ import annotations

import argparse
import math
from typing import TYPE_CHECKING

from tol.cli.commands import help_of
from tol.cli.common import (
    add_accept_option,
    add_json_option,
    add_set_option,
    add_setting,
    configured,
    print_json,
)
from tol.core.settings import check_seed
from tol.core.writing import VIDEO_SUFFIXES, output_file
from tol.lab.settings_files import load_learning
from tol.learn.config import RunConfig
from tol.sim.render import MAX_STRIP, STRIP_FRAMES, VIDEO_SIZE, check_size

if TYPE_CHECKING:
    from tol.learn.replay_file import Controller, Replay


def add_controller_args(p: argparse.ArgumentParser) -> None:
    """GENOME plus where its controller comes from, shared by simulate and render."""
    p.add_argument("genome", metavar="GENOME",
                   help="genome file, a shipped genome's name (spider9), or a replay file "
                        "(written by tol learn -o or tol db best: genome, weights and the "
                        "trial's settings in one)")
    src = p.add_mutually_exclusive_group()
    src.add_argument("--weights", metavar="FILE.json",
                     help="controller file (weights in [0, 1]; a replay file brings its "
                          "trial's settings too); default: --seed 0")
    src.add_argument("--seed", type=int, default=None,
                     help="a random controller from this seed")
    p.add_argument("--config", metavar="FILE.toml", default=None,
                   help="take the [learning.trial] and [world] tables of an experiment, "
                        "comparison or exported trial file; options given here override them")
    add_setting(p, "--duration", RunConfig, TRIAL_FLAGS["--duration"], metavar="S")
    add_set_option(p, "trial and its world", ("learning.trial.", "world."),
                   "world.terrain=hills")


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("simulate", help=help_of("simulate"),
                       description="Run one open-loop trial of a controller and score it "
                                   "with the directed-locomotion fitness.")
    add_controller_args(p)
    add_setting(p, "--target-angle", RunConfig, TRIAL_FLAGS["--target-angle"], metavar="DEG")
    add_json_option(p)
    add_accept_option(p)
    p.set_defaults(func=simulate)

    p = sub.add_parser("render", help=help_of("render"),
                       description="Run one trial and write a video from a camera that "
                                   "follows the robot, or (RUN.png) a strip of frames at "
                                   "even moments of the trial: the gait in one picture.")
    add_controller_args(p)
    p.add_argument("-o", "--output", required=True, metavar="RUN.webm",
                   type=output_file(*VIDEO_SUFFIXES, ".png"),
                   help="RUN.webm (VP9: plays in browsers), RUN.mp4 (MPEG-4 Part 2: "
                        "players such as VLC) or RUN.png (a gait strip)")
    p.add_argument("--frames", type=int, default=STRIP_FRAMES,
                   help=f"frames in a gait strip (RUN.png; default {STRIP_FRAMES}, at most "
                        f"{MAX_STRIP})")
    p.add_argument("--width", type=int, default=VIDEO_SIZE[0], help="of a frame")
    p.add_argument("--height", type=int, default=VIDEO_SIZE[1], help="of a frame")
    add_accept_option(p)
    p.set_defaults(func=render)


TRIAL_FLAGS = {"--duration": "learning.trial.duration", "--target-angle": "world.target_angle"}


def trial_settings(args: argparse.Namespace, replay: Replay | None = None) -> RunConfig:
    """The trial's settings and world: the --config file's (else a replay file's), then
    the flags and --set."""
    flags = {f: k for f, k in TRIAL_FLAGS.items() if hasattr(args, f[2:].replace("-", "_"))}
    base = replay.run if replay is not None and args.config is None else None
    return configured(base or load_learning(args.config), args, flags)


def controller(args: argparse.Namespace) -> Controller:
    """The controller the arguments name (:func:`tol.learn.replay_file.controller`)."""
    from tol.learn.replay_file import controller as controller_of
    from tol.learn.replay_file import replay_of

    if args.seed is not None:
        check_seed("--seed", args.seed)
    held, replay = replay_of(args.genome, args.weights)
    run = trial_settings(args, replay)  # before the genome: [body] registers its kinds
    return controller_of(args.genome, held, replay, run, args.seed)


def simulate(args: argparse.Namespace) -> None:
    from tol.trial.evaluate import Evaluator

    c = controller(args)
    body, params, stored, world = c.body, c.params, c.stored, c.run.world
    result = Evaluator(body, c.run.learning.trial, world=world).evaluate(params)[0]
    if args.json:
        print_json(result.summary(body.name, world.task, params, stored))
        return
    if result.failed:
        print(f"trial failed: {result.failure}")
        return
    parts = result.parts()
    off = (f", {math.degrees(parts['delta']):.1f} degrees off the target direction"
           if "delta" in parts else "")
    print(f"fitness {result.value:.4f} ({world.task}): moved {result.displacement:.3f} m{off}, "
          f"path {result.path_length:.3f} m, {result.sim_seconds:.0f} s simulated in "
          f"{result.wall_seconds:.3f} s")
    if stored is not None:
        print(f"stored fitness {stored:.4f}: "
              + ("replayed to every digit" if stored == result.value else
                 f"the replay differs by {result.value - stored:+.3g}"))


def render(args: argparse.Namespace) -> None:
    from tol.core.progress import Progress
    from tol.trial.film import film_trial

    check_size(args.width, args.height, "video")
    strip = str(args.output).lower().endswith(".png")
    c = controller(args)
    body, params, run = c.body, c.params, c.run
    config = run.learning.trial
    frames = film_trial(body, params, config, args.output, args.width, args.height, run.world,
                        strip=args.frames if strip else None,
                        progress=Progress(config.n_controls, f"filming {config.duration:g} s"))
    if strip:
        print(f"wrote {args.output} ({frames} frames {config.duration / max(frames - 1, 1):g} s "
              "apart)")
    else:
        print(f"wrote {args.output} ({frames} frames at {config.control_hz:g} fps)")
