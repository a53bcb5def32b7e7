"""``tol db``: summaries, lineages and the best individuals of an evolution database."""

from __future__ import annotations

import argparse

from tol.cli.commands import help_of
from tol.cli.common import (
    add_accept_option,
    add_database,
    add_experiment_option,
    add_json_option,
    print_json,
)
from tol.core.places import EXPORT_FOLDER
from tol.core.writing import FIGURE_SUFFIXES, output_file
from tol.db.export import FORMATS
from tol.lab.analysis import BEST_N


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("db", help=help_of("db"),
                       description="Query an evolution database: per-generation summaries, "
                                   "an individual's ancestry, the best individuals.")
    cmds = p.add_subparsers(dest="db_command", required=True, metavar="COMMAND")

    q = cmds.add_parser("summary", help="size, best, mean, median fitness and diversity per "
                                        "generation",
                        description="Print an experiment's table by generation: population, "
                                    "newborns, best, mean and median fitness, morphological "
                                    "diversity and what its mode adds (coverage and QD-score "
                                    "under MAP-Elites).")
    add_database(q)
    add_experiment_option(q)
    add_json_option(q)
    q.set_defaults(func=summary_command)

    q = cmds.add_parser("lineage", help="an individual's ancestors back to generation 0",
                        description="Print an individual's ancestry as a tree: each ancestor "
                                    "with its fitness, body and how it was born, back to "
                                    "generation 0.")
    add_database(q)
    q.add_argument("individual", metavar="INDIVIDUAL", help="database id or key (g3-i2)")
    add_experiment_option(q)
    q.add_argument("--plot", metavar="OUT.png", default=None, type=output_file(*FIGURE_SUFFIXES),
                   help="also draw the ancestry, one row per generation")
    add_json_option(q)
    q.set_defaults(func=lineage_command)

    q = cmds.add_parser("best", help="the best individuals, with files to replay them",
                        description="List an experiment's best individuals and write each "
                                    "one's replay file and genome, with the tol simulate and "
                                    "tol render commands that replay them (and with --view a "
                                    "3-D replay page).")
    add_database(q)
    q.add_argument("-n", type=int, default=BEST_N, help=f"how many (default {BEST_N})")
    add_experiment_option(q)
    q.add_argument("--export", metavar="DIR", default=None,
                   help="write each one's replay and genome files here (default: "
                        f"{EXPORT_FOLDER.format(db='<database>-<hash>', id='<id>')}, in the "
                        "working directory)")
    q.add_argument("--worlds", metavar="TERRAINS", default=None,
                   help="also replay each on these terrains (flat,hills,rough), print and "
                        "store the fitness on each")
    q.add_argument("--view", action="store_true",
                   help="also write each one's 3-D replay page (KEY.view.html: open it in a "
                        "browser, no network needed)")
    add_json_option(q)
    add_accept_option(q)
    q.set_defaults(func=best_command)

    q = cmds.add_parser("export", help="every table as CSV or Parquet files, for pandas",
                        description="Write every table of the database (the schema page of "
                                    "the docs describes them) as DIR/TABLE.csv or "
                                    "DIR/TABLE.parquet, and print how many rows each has.")
    add_database(q)
    q.add_argument("--format", choices=FORMATS, default=FORMATS[0],
                   help=f"(default: {FORMATS[0]}; parquet needs pip install 'tol[parquet]')")
    q.add_argument("-o", "--output", metavar="DIR", required=True,
                   help="the folder to write the tables into")
    add_json_option(q, "the rows per table")
    q.set_defaults(func=export_command)

    q = cmds.add_parser("upgrade", help="migrate a database written by an older tol",
                        description="Bring a database to this tol's schema version, in one "
                                    "transaction; a database already at it is left alone.")
    add_database(q)
    q.set_defaults(func=upgrade_command)


def upgrade_command(args: argparse.Namespace) -> None:
    from tol.db.session import upgrade_database

    before, after = upgrade_database(args.db)
    print(f"{args.db}: schema version {before}" + (f" -> {after}" if after != before
                                                   else ", up to date"))


def export_command(args: argparse.Namespace) -> None:
    from tol.db.export import export_tables

    counts = export_tables(_open(args.db), args.format, args.output)
    if args.json:
        print_json(counts)
        return
    for table, n in counts.items():
        print(f"{args.output}/{table}.{args.format}: {n} rows")


def _open(arg: str, writes: bool = False):
    from tol.learn.store import open_results

    return open_results(arg, writes)


def summary_command(args: argparse.Namespace) -> None:
    from tol.lab.analysis.generations import format_summary
    from tol.lab.analysis.queries import summary

    result = summary(_open(args.db), args.experiment)
    print_json(result) if args.json else print(format_summary(result))


def lineage_command(args: argparse.Namespace) -> None:
    from tol.lab.analysis.lineage import draw_lineage
    from tol.lab.analysis.queries import lineage, render_tree

    tree = lineage(_open(args.db), args.individual, args.experiment)
    if args.plot:
        draw_lineage(tree, args.plot)
    print_json(tree) if args.json else print(render_tree(tree))


def best_command(args: argparse.Namespace) -> None:
    from tol.lab.analysis.best import export_best
    from tol.lab.analysis.terrain_swap import format_worlds, parse_worlds

    terrains = parse_worlds(args.worlds) if args.worlds is not None else None
    rows = export_best(_open(args.db, writes=bool(terrains)), args.n, args.experiment,
                       args.export, view=args.view, terrains=terrains)
    if args.json:
        print_json(rows)
        return
    if terrains:
        print(format_worlds(rows, terrains))
    for r in rows:
        print(f"{r['key']} (id {r['id']}): fitness {r['fitness']:.3f}, {r['modules']} modules, "
              f"{r['hinges']} hinges, born in generation {r['generation']} ({r['origin']})")
        print(f"  {r['simulate']}")
        print(f"  {r['render']}")
        if "view" in r:
            print(f"  3-D replay: {r['view']}")
