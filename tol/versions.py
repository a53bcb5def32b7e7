"""The package versions a result was made with: stored with every run and experiment.

Learning and selection amplify the last digits of a simulation, so a run resumed or
repeated under another MuJoCo (or NumPy, SciPy, scikit-learn, pycma) goes elsewhere; the
versions are recorded so that a resume under other ones says so, and refuses where
exactness was asked for.
"""

from __future__ import annotations

import sys
from functools import cache
from importlib.metadata import PackageNotFoundError, version
from pathlib import Path

from tol.errors import InputError

PACKAGES = ("tol", "mujoco", "numpy", "scipy", "scikit-learn", "cma")
OPTIONAL = ("ribs",)  # extras that change results where used (MAP-Elites): named if installed


COMMIT = "tol commit"  # the key of tol's own git commit among the versions


@cache
def versions() -> dict[str, str]:
    """The versions of :data:`PACKAGES` (and of the :data:`OPTIONAL` ones installed) in
    this process (read from their metadata, so nothing heavy is imported) and, when tol
    runs from a git checkout, its commit: the version number alone does not say which code
    of a checkout ran."""
    out = {}
    for name in PACKAGES + OPTIONAL:
        try:
            out[name] = version(name)
        except PackageNotFoundError:
            if name not in OPTIONAL:
                out[name] = "absent"
        if name == "tol" and tol_commit() is not None:
            out[COMMIT] = tol_commit()
    return out


@cache
def tol_commit() -> str | None:
    """The git commit of the checkout tol itself is imported from (``+changes`` when its
    ``tol/`` differs from that commit), or None when tol is an installed package. Asked
    of tol's own folder, never of the folder a command runs in."""
    import subprocess

    top = Path(__file__).resolve().parent.parent
    if not (top / ".git").exists():
        return None
    try:
        commit = subprocess.run(["git", "-C", str(top), "rev-parse", "--short=12", "HEAD"],
                                capture_output=True, text=True, timeout=10).stdout.strip()
        dirty = subprocess.run(["git", "-C", str(top), "status", "--porcelain", "--", "tol"],
                               capture_output=True, text=True, timeout=10).stdout.strip()
    except (OSError, subprocess.SubprocessError):
        return None
    return f"{commit}{'+changes' if dirty else ''}" if commit else None


def changed(stored: dict[str, str] | None) -> list[str]:
    """``name then -> now`` for each package whose version differs from the stored one."""
    if not stored:
        return []
    now = versions()
    return [f"{k} {stored[k]} -> {now.get(k, 'absent')}" for k in sorted(stored)
            if stored[k] != now.get(k, "absent")]


def check_versions(stored: dict[str, str] | None, what: str, exact: bool) -> None:
    """Say in one line that ``what`` was made under other versions; refuse if ``exact``."""
    diff = changed(stored)
    if not diff:
        return
    line = (f"{what} was made with other package versions ({', '.join(diff)}): "
            "the results will not match a run made under one set")
    if exact:
        raise InputError(f"{line}; install the versions it was made with "
                         "(requirements.lock), or resume without --exact")
    sys.stderr.write(f"note: {line}\n")


def provenance(command: str, stored: list[dict[str, str] | None] | None = None,
               what: str = "runs") -> str:
    """One Markdown line saying what made a result: the command, tol's commit (with
    ``+changes`` when its code differed from it; an installed tol has its version only)
    and the versions; with ``stored`` (the versions each of the ``what`` behind the result
    recorded), what those were, since a report may be written later than its runs."""
    line = f"Made by `{command}` ({_listed(versions())})."
    if stored is not None:
        sets = sorted({_listed(s) if s else "not recorded" for s in stored})
        line += f" Its {len(stored)} {what} recorded: {'; '.join(sets)}."
    return line + "\n"


def _listed(packages: dict[str, str]) -> str:
    return ", ".join(f"{k} {v}" for k, v in packages.items())
