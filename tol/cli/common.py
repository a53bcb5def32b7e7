"""Helpers shared by the subcommands."""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path
from typing import Any

import networkx as nx

from tol.errors import InputError
from tol.genome.io import load_genome

GENOMES_DIR = Path("genomes")


class Parser(argparse.ArgumentParser):
    """An argument parser whose errors are one line on stderr and exit status 2."""

    def error(self, message: str) -> None:  # type: ignore[override]
        sys.stderr.write(f"{self.prog}: error: {message}\n")
        raise SystemExit(2)


def genome_path(arg: str) -> Path:
    """A genome file, or the name of one in ``genomes/`` (``spider9``)."""
    path = Path(arg)
    if path.is_file():
        return path
    named = GENOMES_DIR / f"{arg}.json"
    if path.suffix == "" and named.is_file():
        return named
    raise InputError(f"{arg}: no such genome file")


def read_genome(arg: str) -> nx.DiGraph:
    """Load a genome given as a path or a seed name."""
    return load_genome(genome_path(arg))


def print_json(obj: Any) -> None:
    json.dump(obj, sys.stdout, indent=2, default=_default)
    sys.stdout.write("\n")


def _default(o: Any) -> Any:
    try:
        import numpy as np

        if isinstance(o, np.generic):
            return o.item()
        if isinstance(o, np.ndarray):
            return o.tolist()
    except ImportError:  # pragma: no cover
        pass
    raise TypeError(f"{type(o).__name__} is not JSON serialisable")
