"""What ships inside the package, found by name from any working directory.

``tol/data/`` holds the paper's seed genomes (``genomes/``), the example experiment,
comparison and study files (``experiments/``), the learned controllers of the seed
robots (``learned/``) and the vision model. In the repository ``tol/data/genomes``
and ``tol/data/experiments`` are links to the top-level ``genomes/`` and
``experiments/``, where people look for them (one copy; a wheel carries the files).

A name the user gives (``spider9``, ``quick``) is a file in the working directory
first: the path as typed, then the path with the kind's suffix; only a bare name (no
folder, no suffix) falls back to the shipped file of that name.
"""

from __future__ import annotations

from pathlib import Path

DATA = Path(__file__).resolve().parents[1] / "data"
GENOMES = DATA / "genomes"
EXPERIMENTS = DATA / "experiments"
LEARNED = DATA / "learned"


def find(name_or_path: str | Path, folder: Path, suffix: str) -> Path | None:
    """The file a name means, or None: the working directory first, then ``folder``."""
    path = Path(name_or_path)
    if path.is_file():
        return path
    bare = path.suffix == "" and len(path.parts) == 1
    if bare and path.with_suffix(suffix).is_file():
        return path.with_suffix(suffix)
    if bare and (folder / f"{path}{suffix}").is_file():
        return folder / f"{path}{suffix}"
    return None


def names(folder: Path, suffix: str) -> list[str]:
    """The names shipped in ``folder`` (for help texts and messages)."""
    return sorted(p.stem for p in folder.glob(f"*{suffix}"))


def find_experiment(name_or_path: str | Path) -> Path:
    """An experiment, comparison or study file, or the name of a shipped one (``quick``);
    a name that is neither is returned as given, for the reader to refuse."""
    return find(name_or_path, EXPERIMENTS, ".toml") or Path(name_or_path)
