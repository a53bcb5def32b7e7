"""MkDocs hooks: the reference pages are generated from the code at build time, so they
cannot drift from it, and the committed results (figures under ``experiments/results/``)
are served as they are, never copied into the docs. A page asks for a part with a
marker line, ``<!-- generated: NAME -->``: ``cli`` (every command's help, from the
argparse parsers), ``settings`` (the configuration tree, as ``tol config --defaults``
prints it), ``schema`` (the database tables, from the SQLAlchemy models)."""

from __future__ import annotations

import argparse
import re

MARKER = re.compile(r"^<!-- generated: (\w+) -->$", re.M)


def _cli() -> str:
    from tol.cli.main import build_parser

    parser = build_parser()
    out = ["```text", parser.format_help().rstrip(), "```"]
    for name, sub in _commands(parser):
        out += ["", f"## tol {name}", "", "```text", sub.format_help().rstrip(), "```"]
    return "\n".join(out)


def _commands(parser: argparse.ArgumentParser, prefix: str = ""):
    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction):
            for name, sub in action.choices.items():
                full = f"{prefix}{name}"
                nested = any(isinstance(a, argparse._SubParsersAction) for a in sub._actions)
                if not nested:
                    yield full, sub
                yield from _commands(sub, f"{full} ")


def _settings() -> str:
    from tol.evolution.experiment import experiment_template

    return "```toml\n" + experiment_template() + "```"


def _schema() -> str:
    from tol.db import models
    from tol.db.migrations import SCHEMA_VERSION

    out = [f"Schema version {SCHEMA_VERSION} (`meta.schema_version`).", "",
           "```text", models.__doc__.strip(), "```"]
    for table in models.Base.metadata.sorted_tables:
        out += ["", f"## {table.name}", "", "| column | type | null | key |",
                "|---|---|---|---|"]
        for c in table.columns:
            key = "primary" if c.primary_key else (
                f"-> {next(iter(c.foreign_keys)).target_fullname}" if c.foreign_keys else "")
            out.append(f"| `{c.name}` | {c.type} | {'yes' if c.nullable else 'no'} | {key} |")
    return "\n".join(out)


PARTS = {"cli": _cli, "settings": _settings, "schema": _schema}
RESULTS = "experiments/results"
SERVED = (".png", ".svg", ".webm")


def on_files(files, config, **_):
    """The results' figures as files of the site, at ``experiments/results/...``: a page
    links them as ``../experiments/results/NAME/FIGURE.png`` from a page one folder deep."""
    from pathlib import Path

    from mkdocs.structure.files import File

    root = Path(config["config_file_path"]).parent
    for path in sorted((root / RESULTS).rglob("*")):
        if path.suffix in SERVED:
            files.append(File(str(path.relative_to(root)), str(root), config["site_dir"],
                              config["use_directory_urls"]))
    return files


def on_page_markdown(markdown: str, **_) -> str:
    return MARKER.sub(lambda m: PARTS[m.group(1)](), markdown)
