"""``tol body``: look at, convert and export genomes."""

from __future__ import annotations

import argparse

from tol.cli.commands import help_of
from tol.cli.common import add_json_option, add_set_option, configured, print_json
from tol.core.writing import PICTURE_SUFFIXES, output_file
from tol.sim.render import PICTURE_SIZE, check_size

GENOME_HELP = "genome file (.json or Revolve .yaml) or a shipped genome's name (spider9)"


def register(sub: argparse._SubParsersAction) -> None:
    body = sub.add_parser("body", help=help_of("body"),
                          description="Inspect, convert, export and picture genomes.")
    cmds = body.add_subparsers(dest="body_command", required=True, metavar="COMMAND")

    p = cmds.add_parser("info", help="counts, frame of reference and CPG size of a genome",
                        description="Print a genome's modules, joints (with their place in "
                                    "the frame of reference) and the number of CPG weights.")
    p.add_argument("genome", metavar="GENOME", help=GENOME_HELP)
    add_json_option(p)
    p.set_defaults(func=info)

    p = cmds.add_parser("import-revolve", help="convert a Revolve robot YAML file",
                        description="Convert a Revolve robot YAML file into a tol genome.")
    p.add_argument("yaml", metavar="FILE.yaml", help="a Revolve robot file (body: core, children)")
    p.add_argument("-o", "--output", required=True, metavar="FILE.json",
                   type=output_file(".json"), help="the tol genome file to write")
    p.set_defaults(func=import_revolve)

    p = cmds.add_parser("export", help="write the MuJoCo model of a genome",
                        description="Write a genome's MuJoCo model (world and robot) as MJCF.")
    p.add_argument("genome", metavar="GENOME", help=GENOME_HELP)
    p.add_argument("--mjcf", required=True, metavar="OUT.xml", type=output_file(),
                   help="the MJCF file to write (checked to compile back to the same model)")
    add_world_options(p)
    p.set_defaults(func=export)

    p = cmds.add_parser("picture", help="render a genome's body to PNG (offscreen)",
                        description="Render the robot offscreen to a PNG file.")
    p.add_argument("genome", metavar="GENOME", help=GENOME_HELP)
    p.add_argument("-o", "--output", required=True, metavar="OUT.png",
                   type=output_file(*PICTURE_SUFFIXES), help="the picture to write")
    p.add_argument("--width", type=int, default=PICTURE_SIZE[0],
                   help=f"in pixels (default {PICTURE_SIZE[0]})")
    p.add_argument("--height", type=int, default=PICTURE_SIZE[1],
                   help=f"in pixels (default {PICTURE_SIZE[1]})")
    add_world_options(p)
    p.set_defaults(func=picture)


def add_world_options(p: argparse.ArgumentParser) -> None:
    """The world a body is shown or exported in: a file's [world] table, then --set."""
    p.add_argument("--config", metavar="FILE.toml", default=None,
                   help="take the [world] table of an experiment, comparison or exported "
                        "trial file (its terrain); --set overrides it")
    add_set_option(p, "world", ("world.",), "world.terrain=hills")


def world_of(args: argparse.Namespace):
    """The world the arguments name (the flat floor by default)."""
    from tol.lab.settings_files import load_learning

    return configured(load_learning(args.config), args, {}).world


def info(args: argparse.Namespace) -> None:
    from tol.body import build_body, frame_of_reference
    from tol.genome.io import load_genome

    summary = frame_of_reference(build_body(load_genome(args.genome)))
    if args.json:
        print_json(summary)
        return
    print(f"{summary['name']}: {summary['modules']} modules, {summary['hinges']} hinges, "
          f"{summary['bricks']} bricks")
    print(f"CPG: {summary['hinges']} oscillators + {summary['coupled_pairs']} couplings = "
          f"{summary['cpg_weights']} weights")
    sides = summary["sides"]
    print(f"joints: {sides['left']} left, {sides['right']} right, {sides['middle']} middle")
    for j in summary["joints"]:
        print(f"  {j['id']:<16} ({j['x']:>3}, {j['y']:>3}, {j['z']:>3})  {j['side']:<6}  "
              f"{j['axis']}")
    print("modules (grid x East, y North, z up):")
    for m in summary["grid"]:
        print(f"  {m['id']:<16} ({m['x']:>3}, {m['y']:>3}, {m['z']:>3})  {m['type']}")


def import_revolve(args: argparse.Namespace) -> None:
    from tol.body.layout import import_revolve as write_genome

    g = write_genome(args.yaml, args.output)
    print(f"wrote {args.output} ({g.number_of_nodes()} modules)")


def export(args: argparse.Namespace) -> None:
    from tol.body import build_body
    from tol.genome.io import load_genome
    from tol.sim.model import export_mjcf

    export_mjcf(build_body(load_genome(args.genome)), world_of(args), args.mjcf)
    print(f"wrote {args.mjcf}")


def picture(args: argparse.Namespace) -> None:
    from tol.body import build_body
    from tol.genome.io import load_genome
    from tol.trial.film import picture_body

    check_size(args.width, args.height, "picture")
    picture_body(build_body(load_genome(args.genome)), args.output, args.width, args.height,
                 world_of(args))
    print(f"wrote {args.output}")
