"""Where tol keeps what it makes, relative to the working directory unless a path is
given: every command and library call that picks a default place takes it from here."""

from __future__ import annotations

from pathlib import Path

from tol.core.errors import InputError
from tol.core.writing import file_stem, writable_output

DATABASES = Path("database")  # SQLite files, and the files of the best individuals
RESULTS = Path("experiments") / "results"  # tables and figures of comparisons and studies
# tol db best --export's: {db} is the database's stem and a hash of its address
EXPORT_FOLDER = str(DATABASES / "best" / "{db}" / "experiment-{id}")
REPETITION_SEEDS = (1, 2, 3)  # the seeds a comparison or a study repeats over by default


def database_of(name: str) -> str:
    """The default SQLite file of an experiment, comparison or study named ``name``."""
    return str(DATABASES / f"{file_stem(name)}.db")


DEFAULT_DATABASE = database_of("tol")  # where runs are stored unless told, from here


def results_of(name: str) -> Path:
    """The default folder of a comparison's or a study's table and figures."""
    return RESULTS / file_stem(name)


def committed(folder: str | Path) -> list[str]:
    """The files under ``folder`` that a git checkout holding it tracks (none outside a
    checkout, or without git): committed results a run must not replace unasked."""
    import subprocess

    path = Path(folder).resolve()
    root = next((p for p in (path, *path.parents) if (p / ".git").exists()), None)
    if root is None or not path.is_dir():
        return []
    try:
        listed = subprocess.run(["git", "-C", str(root), "ls-files", "-z", "--",
                                 str(path.relative_to(root))], capture_output=True,
                                timeout=60, check=True).stdout
    except (OSError, subprocess.SubprocessError):
        return []
    return [name for name in listed.decode(errors="replace").split("\0") if name]


def writable_results(folder: str | Path, replace: bool = False,
                     elsewhere: str = "--set compare.output=DIR") -> Path:
    """A results folder a comparison or study may write: as :func:`writable_output`, and
    not one holding committed results unless ``replace`` (``--replace-results``);
    ``elsewhere`` says how to name another."""
    path = writable_output(folder, folder=True)
    if not replace and (tracked := committed(path)):
        raise InputError(f"{path} holds committed results ({len(tracked)} files in git): "
                         f"name another output folder ({elsewhere}), or pass "
                         "--replace-results to update them")
    return path
