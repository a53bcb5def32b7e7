"""Where tol keeps what it makes, relative to the working directory unless a path is
given: every command and library call that picks a default place takes it from here."""

from __future__ import annotations

from pathlib import Path

from tol.files import file_stem

DATABASES = Path("database")  # SQLite files, and the files of the best individuals
RESULTS = Path("experiments") / "results"  # tables and figures of comparisons and studies
# tol db best --export's: {db} is the database's stem and a hash of its address
EXPORT_FOLDER = str(DATABASES / "best" / "{db}" / "experiment-{id}")
REPETITION_SEEDS = (1, 2, 3)  # the seeds a comparison or a study repeats over by default


def database_of(name: str) -> str:
    """The default SQLite file of an experiment, comparison or study named ``name``."""
    return str(DATABASES / f"{file_stem(name)}.db")


def results_of(name: str) -> Path:
    """The default folder of a comparison's or a study's table and figures."""
    return RESULTS / file_stem(name)
