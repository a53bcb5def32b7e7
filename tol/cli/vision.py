"""``tol vision``: train the camera's detectors and measure them on held-out renders."""

from __future__ import annotations

import argparse

from tol.cli.commands import help_of
from tol.cli.common import add_json_option, print_json
from tol.core.errors import InputError
from tol.core.settings import check_seed
from tol.vision.settings import EVAL_SCENES, KINDS, MODEL_PATH, TRAIN_SCENES

MAX_SCENES = 100_000


def register(sub: argparse._SubParsersAction) -> None:
    vision = sub.add_parser("vision", help=help_of("vision"),
                            description="Train and evaluate the robot camera's detectors "
                                        "(colour ROIs, HOG, linear SVM per kind).")
    cmds = vision.add_subparsers(dest="vision_command", required=True, metavar="COMMAND")

    p = cmds.add_parser(
        "train", help="render a training set from a seed and fit the SVMs",
        description="Render training scenes from the project's worlds (the seed decides "
                    "everything: the same seed gives the same model) and fit one linear "
                    f"SVM per kind. Write the model to -o FILE.npz, or with --install "
                    f"replace the shipped model ({MODEL_PATH}). It prints an estimate "
                    "before it starts.")
    p.add_argument("--seed", type=int, default=0, help="random seed (default 0)")
    p.add_argument("--n", type=int, default=TRAIN_SCENES, metavar="SCENES",
                   help=f"training scenes per kind (default {TRAIN_SCENES})")
    p.add_argument("--kind", choices=KINDS, action="append",
                   help="train only this kind (repeatable; default both)")
    out = p.add_mutually_exclusive_group(required=True)
    out.add_argument("-o", "--output", metavar="FILE.npz", help="where to write the model")
    out.add_argument("--install", action="store_true",
                     help="overwrite the model shipped with the package")
    add_json_option(p)
    p.set_defaults(func=train)

    p = cmds.add_parser(
        "eval", help="precision, recall and angle error on held-out renders",
        description="Detect on held-out renders (a stream the training never draws from) "
                    "and print, per kind, precision, recall and the absolute angle error "
                    "in degrees (median and 90th percentile, overall and within 3 m). It "
                    "prints an estimate before it starts.")
    p.add_argument("--model", metavar="FILE.npz",
                   help="the model to evaluate (default: the shipped one)")
    p.add_argument("--seed", type=int, default=0, help="random seed (default 0)")
    p.add_argument("--n", type=int, default=EVAL_SCENES, metavar="SCENES",
                   help=f"held-out scenes per kind (default {EVAL_SCENES})")
    p.add_argument("--kind", choices=KINDS, action="append",
                   help="evaluate only this kind (repeatable; default both)")
    add_json_option(p)
    p.set_defaults(func=evaluate)


def _check(args: argparse.Namespace) -> tuple[str, ...]:
    check_seed("--seed", args.seed)
    if not 1 <= args.n <= MAX_SCENES:
        raise InputError(f"--n must be between 1 and {MAX_SCENES}, not {args.n}")
    return tuple(dict.fromkeys(args.kind or KINDS))


def train(args: argparse.Namespace) -> None:
    from tol.core.progress import Progress
    from tol.vision.train import train_to_file

    kinds = _check(args)
    path = MODEL_PATH if args.install else args.output
    model = train_to_file(path, args.seed, args.n, kinds, progress=Progress(
        args.n * len(kinds), "rendering scenes", enabled=not args.json))
    if args.json:
        print_json({"path": str(path), **model.meta})
        return
    print(f"wrote {path} (seed {args.seed}, {args.n} scenes per kind, "
          f"{model.meta['seconds']} s)")
    for kind, c in model.meta["kinds"].items():
        print(f"  {kind:<7} {c['positives']} positive and {c['negatives']} negative ROIs, "
              f"training accuracy {c['train_accuracy']:.3f}")


def evaluate(args: argparse.Namespace) -> None:
    from tol.vision.train import evaluate as measure
    from tol.vision.train import load_model

    kinds = _check(args)
    from tol.core.progress import Progress

    model = load_model(args.model)
    result = measure(model, args.seed, args.n, kinds,
                     progress=Progress(args.n * len(kinds), "detecting on scenes",
                                       enabled=not args.json))
    result["model"] = str(args.model or MODEL_PATH)
    if args.json:
        print_json(result)
        return
    print(f"model {result['model']}, held-out seed {args.seed}, {args.n} scenes per kind")
    print(f"{'kind':<7} {'precision':>9} {'recall':>7} {'angle error median/p90 (deg)':>30}"
          f" {'within 3 m':>13}")
    for kind in kinds:
        r = result[kind]
        print(f"{kind:<7} {r['precision']:>9.3f} {r['recall']:>7.3f} "
              f"{_spread(r['angle_error']):>30} {_spread(r['angle_error_within_3m']):>13}")


def _spread(s: dict) -> str:
    if not s["n"]:
        return "-"
    return f"{s['median']:.2f} / {s['p90']:.2f}"
