"""Genomes as settings name them: the paper's seed robots, and what a name in a file means.

A settings tree lists and rewrites these names without reading a genome, so nothing here
needs networkx (a command's help imports none of it); :mod:`tol.genome.io` reads them.
"""

from __future__ import annotations

import os
from pathlib import Path

SEED_ROBOTS = ("spider9", "gecko7", "babyA")  # the paper's robots (genomes/, shipped)


def beside(name: str, file: str | Path) -> str:
    """A genome a file names, as the working folder reaches it: a path beside ``file``
    first (a ``genomes/`` folder next to an experiment file), then the working folder, then
    the shipped genomes (:func:`find_genome`). A name that means the same file from both
    is kept as written, so a file run from its own folder stores what it says."""
    near = Path(file).parent / name
    if not isinstance(name, str) or Path(name).is_absolute() or not near.is_file():
        return name
    here = Path(name)
    if here.is_file() and here.resolve() == near.resolve():
        return name
    return os.path.relpath(near)
