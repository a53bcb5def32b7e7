"""What made a result: the package versions, tol's own commit, the machine, and the code of
every part of the user's, stored with every run and experiment.

Learning and selection amplify the last digits of a simulation, so a run resumed or
repeated under another MuJoCo (or NumPy, SciPy, scikit-learn, pycma) goes elsewhere; the
versions are recorded so that a resume under other ones says so, and refuses where
exactness was asked for. User code is recorded as a :class:`Source`: the name and the
module's file with the SHA-256 of its contents, and the same of every module of the
user's it brings with it (a helper it imports, at import time or referenced from its
names), so that a resume or replay with code that changed or vanished since is refused
in one line.
"""

from __future__ import annotations

import hashlib
import os
import platform
import site
import sys
import sysconfig
from collections.abc import Iterable, Iterator
from contextlib import contextmanager
from contextvars import ContextVar
from dataclasses import asdict, dataclass
from datetime import UTC, datetime
from functools import cache
from importlib.metadata import PackageNotFoundError, version
from pathlib import Path
from types import ModuleType
from typing import Any

from tol.core.errors import InputError
from tol.core.settings import as_run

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

    top = Path(__file__).resolve().parents[2]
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


def machine() -> dict[str, Any]:
    """What the figures were measured on (MuJoCo's version read from its metadata, so
    nothing heavy is imported)."""
    cpu = platform.processor() or "unknown"
    try:
        with open("/proc/cpuinfo") as f:
            names = [line.split(":", 1)[1].strip() for line in f if line.startswith("model name")]
        cpu = names[0] if names else cpu
    except OSError:
        pass
    return {"cpu": cpu, "cores": os.cpu_count(), "python": platform.python_version(),
            "mujoco": version("mujoco"), "system": platform.platform()}


def machine_now() -> dict[str, Any]:
    """Where, beside what and with what something starts now: the host, its cores and its
    1-minute load average (runnable processes), the time, for reading a time it measures,
    and the package versions with tol's commit (:func:`versions`), for knowing which code
    ran each stretch of something resumed."""
    return {"host": platform.node(), "cores": os.cpu_count(), "load": os.getloadavg()[0],
            "at": datetime.now(UTC).replace(tzinfo=None).isoformat(), "versions": versions()}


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


def made_by(command: str, stored: list[list[dict[str, str] | None]] | None = None,
            what: str = "runs") -> str:
    """One Markdown line saying what made a result: the command, tol's commit (with
    ``+changes`` when its code differed from it; an installed tol has its version only)
    and the versions; with ``stored`` (for each of the ``what`` behind the result, the
    versions it recorded: when made and at each later start), what those were, since a
    report may be written later than its runs and a run resumed under other code. Under
    ``TOL_SET`` the command is shown with it, since it set what ran."""
    line = f"Made by `{as_run(command)}` ({_listed(versions())})."
    if stored is not None:
        sets = sorted({_listed(s) if s else "not recorded" for each in stored for s in each})
        line += f" Its {len(stored)} {what} recorded: {'; '.join(sets)}."
    return line + "\n"


def _listed(packages: dict[str, str]) -> str:
    return ", ".join(f"{k} {v}" for k, v in packages.items())


@dataclass(frozen=True)
class Helper:
    """A module of the user's that a part brought with it, by its file's hash."""

    module: str
    file: str
    sha256: str


@dataclass(frozen=True)
class Source:
    """Which code a part came from: a built-in's name, or user code with its hash and the
    user modules it brought with it (its helpers)."""

    name: str
    module: str | None = None
    file: str | None = None
    sha256: str | None = None
    helpers: tuple[Helper, ...] = ()

    def to_dict(self) -> dict[str, Any]:
        """As stored; user code always lists its helpers (a run stored before they were
        recorded has no ``helpers`` and is checked by its named file only)."""
        d = {k: v for k, v in asdict(self).items() if v is not None and k != "helpers"}
        if self.module is not None:
            d["helpers"] = [asdict(h) for h in self.helpers]
        return d


def builtin(name: str) -> Source:
    return Source(name)


# module name -> the user modules its first import brought (a later import brings none)
_IMPORTED: dict[str, frozenset[str]] = {}


@cache
def _installation() -> tuple[Path, ...]:
    """Where Python, its packages and tol itself live: code there is recorded by the
    package versions, not by hash."""
    roots = {sys.prefix, sys.base_prefix, sys.exec_prefix, site.getusersitepackages(),
             *sysconfig.get_paths().values(), str(Path(__file__).resolve().parents[1])}
    return tuple(Path(r).resolve() for r in roots if r)


def _user_file(module: ModuleType) -> str | None:
    """The file of a module of the user's (a ``.py`` file outside the installation)."""
    file = getattr(module, "__file__", None)
    if not isinstance(file, str) or not file.endswith(".py"):
        return None
    path = Path(file).resolve()
    if any(path.is_relative_to(root) for root in _installation()):
        return None
    return str(path)


def _referenced(module: ModuleType) -> Iterable[ModuleType]:
    """The modules a module's names point at: imported modules, and the modules that
    defined the functions and classes it imported."""
    for value in list(vars(module).values()):
        if isinstance(value, ModuleType):
            yield value
            continue
        try:
            owner = getattr(value, "__module__", None)
        except Exception:  # an object of the user's may raise anything when asked
            continue
        if isinstance(owner, str) and owner in sys.modules:
            yield sys.modules[owner]


def helpers_of(module: ModuleType) -> tuple[Helper, ...]:
    """Every module of the user's that ``module`` brings with it: those its first import
    imported and those its names point at, followed through each helper's own names.
    Their hashes are read now, so an edit since shows."""
    todo = [sys.modules[m] for m in _IMPORTED.get(module.__name__, ()) if m in sys.modules]
    todo += _referenced(module)
    seen, found = {module.__name__}, {}
    while todo:
        m = todo.pop()
        if m.__name__ in seen:
            continue
        seen.add(m.__name__)
        file = _user_file(m)
        if file is not None:
            found[m.__name__] = file
            todo += _referenced(m)
    return tuple(Helper(n, f, _sha256(f)) for n, f in sorted(found.items()))


def user_source(name: str, module: ModuleType, brought: set[str]) -> Source:
    """The record of ``name`` loaded from the user's ``module``, whose first import
    ``brought`` those other modules with it (a later import brings none, so the first
    import's are kept)."""
    _IMPORTED.setdefault(module.__name__, frozenset(brought))
    file = getattr(module, "__file__", None)
    return Source(name, module.__name__, str(Path(file).resolve()) if file else None,
                  _sha256(file) if file else None, helpers_of(module))


def _sha256(path: str) -> str:
    return hashlib.sha256(Path(path).read_bytes()).hexdigest()


def source_from(stored: dict[str, Any]) -> Source:
    """A :class:`Source` from its stored form."""
    helpers = tuple(Helper(**h) for h in stored.get("helpers", ()))
    known = {"name", "module", "file", "sha256"}  # a part's record may say more (its numbers)
    return Source(**{k: v for k, v in stored.items() if k in known}, helpers=helpers)


# within accepting_changed_code(): the changes accepted so far (None: changes are refused)
_ACCEPTED: ContextVar[list[str] | None] = ContextVar("accepted", default=None)


@contextmanager
def accepting_changed_code() -> Iterator[list[str]]:
    """Within, a resume, reuse or replay whose user code changed since is said in one line
    on stderr and goes on instead of being refused (``--accept-changed-code``); the
    callers that store runs then record the new sources beside the old ones. Yields the
    lines of the changes accepted."""
    token = _ACCEPTED.set([])
    try:
        yield _ACCEPTED.get()
    finally:
        _ACCEPTED.reset(token)


def _changed(line: str) -> bool:
    """Refuse a change of code, or (accepting) note it and return True."""
    accepted = _ACCEPTED.get()
    if accepted is None:
        raise InputError(line)
    accepted.append(line)
    sys.stderr.write(f"note: {line}; accepted (--accept-changed-code): the new code is "
                     "recorded beside the old\n")
    return True


def check_same(stored: dict[str, Any] | None, now: Source, what: str) -> bool:
    """A resume or replay runs the code that made the run, or is refused in one line (or,
    accepting changed code, noted: then True). A run stored before helpers were recorded
    is checked by its named file only; a part stored under another name is another part
    (a replay on another terrain), not checked."""
    if not stored or stored.get("name") != now.name:
        return False
    if stored.get("sha256") not in (None, now.sha256):
        return _changed(f"{what}: {now.name} is not the code that made it (module "
                        f"{now.module} at {now.file} has changed since: sha256 "
                        f"{str(stored['sha256'])[:12]} then, {str(now.sha256)[:12]} now)")
    if "helpers" not in stored:
        return False
    then = {h["module"]: h for h in stored["helpers"]}
    current = {h.module: h for h in now.helpers}
    for name in sorted(set(then) | set(current)):
        a, b = then.get(name, {}).get("sha256"), getattr(current.get(name), "sha256", None)
        if a != b:
            file = current[name].file if name in current else then[name]["file"]
            return _changed(f"{what}: {now.name} is not the code that made it (its helper "
                            f"module {name} at {file} has changed since: sha256 "
                            f"{str(a)[:12] if a else 'absent'} then, "
                            f"{str(b)[:12] if b else 'absent'} now)")
    return False
