"""``tol db``: summaries, lineages and the best individuals of an evolution database."""

from __future__ import annotations

import argparse
import shlex
from pathlib import Path

from tol.cli.common import print_json
from tol.errors import InputError
from tol.files import writable_output


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("db", help="query a lineage database",
                       description="Query an evolution database: per-generation summaries, "
                                   "an individual's ancestry, the best individuals.")
    cmds = p.add_subparsers(dest="db_command", required=True, metavar="COMMAND")

    q = cmds.add_parser("summary", help="size, best, mean, median fitness and diversity per "
                                        "generation")
    q.add_argument("db", metavar="DB")
    q.add_argument("--experiment", type=int, default=None, help="default: the latest")
    q.add_argument("--json", action="store_true")
    q.set_defaults(func=summary_command)

    q = cmds.add_parser("lineage", help="an individual's ancestors back to generation 0")
    q.add_argument("db", metavar="DB")
    q.add_argument("individual", metavar="INDIVIDUAL", help="database id or key (g3-i2)")
    q.add_argument("--experiment", type=int, default=None)
    q.add_argument("--plot", metavar="OUT.png", default=None,
                   help="also draw the ancestry, one row per generation")
    q.add_argument("--json", action="store_true")
    q.set_defaults(func=lineage_command)

    q = cmds.add_parser("best", help="the best individuals, with files to replay them")
    q.add_argument("db", metavar="DB")
    q.add_argument("-n", type=int, default=5, help="how many (default 5)")
    q.add_argument("--experiment", type=int, default=None)
    q.add_argument("--export", metavar="DIR", default=None,
                   help="write each one's genome and weights files here "
                        "(default: database/best/<experiment>)")
    q.add_argument("--json", action="store_true")
    q.set_defaults(func=best_command)


def _open(arg: str):
    from tol.db.session import open_database

    return open_database(arg, create=False)


def summary_command(args: argparse.Namespace) -> None:
    from tol.cli.evolve import format_summary
    from tol.db.queries import summary

    result = summary(_open(args.db), args.experiment)
    print_json(result) if args.json else print(format_summary(result))


def lineage_command(args: argparse.Namespace) -> None:
    from tol.db.queries import draw_lineage, lineage, render_tree

    if args.plot:
        writable_output(args.plot)
    tree = lineage(_open(args.db), args.individual, args.experiment)
    if args.plot:
        draw_lineage(tree, args.plot)
    print_json(tree) if args.json else print(render_tree(tree))


def best_command(args: argparse.Namespace) -> None:
    from tol.brain.weights import save_weights
    from tol.db.queries import best, experiment_id
    from tol.files import write_atomic
    from tol.genome.io import genome_from_dict, genome_to_dict

    if args.n < 1:
        raise InputError("-n must be at least 1")
    db = _open(args.db)
    exp = experiment_id(db, args.experiment)
    rows = best(db, args.n, exp)
    folder = Path(args.export or f"database/best/experiment-{exp}")
    import json

    for r in rows:
        genome = genome_from_dict(r["genome"])
        gfile = folder / f"{r['key']}.genome.json"
        wfile = folder / f"{r['key']}.weights.json"
        write_atomic(gfile, json.dumps(genome_to_dict(genome), indent=2) + "\n")
        save_weights(wfile, r["weights"], genome=r["key"], fitness=r["fitness"],
                     individual=r["id"], learning_run=r["learning_run"])
        duration = f" --duration {r['duration']:g}" if r["duration"] else ""
        if r["target_angle"]:
            duration += f" --target-angle {r['target_angle']:g}"
        r["genome_file"], r["weights_file"] = str(gfile), str(wfile)
        r["simulate"] = (f"tol simulate {shlex.quote(str(gfile))} --weights "
                         f"{shlex.quote(str(wfile))}{duration}")
        seconds = f" --duration {r['duration']:g}" if r["duration"] else ""
        r["render"] = (f"tol render {shlex.quote(str(gfile))} --weights "
                       f"{shlex.quote(str(wfile))}{seconds} -o {r['key']}.mp4")
        del r["genome"]
    if args.json:
        print_json(rows)
        return
    for r in rows:
        print(f"{r['key']} (id {r['id']}): fitness {r['fitness']:.3f}, {r['modules']} modules, "
              f"{r['hinges']} hinges, born in generation {r['generation']} ({r['origin']})")
        print(f"  {r['simulate']}")
        print(f"  {r['render']}")
