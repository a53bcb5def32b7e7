"""Parts a researcher replaces from their own code: found by name, recorded exactly.

A learner, a task or a terrain is either a built-in name (``"bea"``, ``"directed"``,
``"hills"``) or ``"module:name"``: ``name`` in the Python module ``module``, which is
imported from ``sys.path`` with the folder the command runs in first, as ``python -m``
would. What ran is recorded as a :class:`Source`: the name and, for user code, the
module's file and the SHA-256 of its contents, so a stored run says which code made it,
and a resume or replay with code that changed or vanished since is refused in one line.
"""

from __future__ import annotations

import hashlib
import importlib
import os
import re
import sys
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

from tol.errors import InputError

USER_NAME = re.compile(r"^[A-Za-z_][\w.]*:[A-Za-z_]\w*$")  # module.path:Name


def is_user_name(name: str) -> bool:
    """Whether a name points into user code (``module:Name``) rather than at a built-in."""
    return ":" in name


def check_name(name: str, kind: str, builtin: tuple[str, ...]) -> None:
    """A known built-in or a well-formed ``module:Name``, else one line listing both."""
    if name in builtin or (isinstance(name, str) and USER_NAME.match(name)):
        return
    raise InputError(f"unknown {kind} {name!r} (known: {', '.join(builtin)}; or "
                     "module:Name for your own)")


@dataclass(frozen=True)
class Source:
    """Which code a part came from: a built-in's name, or user code with its hash."""

    name: str
    module: str | None = None
    file: str | None = None
    sha256: str | None = None

    def to_dict(self) -> dict[str, Any]:
        return {k: v for k, v in asdict(self).items() if v is not None}


def builtin(name: str) -> Source:
    return Source(name)


def load_user(name: str, kind: str) -> tuple[Any, Source]:
    """The object ``module:Name`` points at and where it came from; one line if the
    module does not import or has no such name."""
    module_name, _, attr = name.partition(":")
    cwd = os.getcwd()
    if cwd not in sys.path:
        sys.path.insert(0, cwd)
    try:
        module = importlib.import_module(module_name)
    except Exception as e:  # the user's module: any error while importing it is theirs
        raise InputError(f"{kind} {name}: module {module_name!r} does not import "
                         f"({type(e).__name__}: {e})") from None
    if not hasattr(module, attr):
        raise InputError(f"{kind} {name}: module {module_name!r} has no {attr!r}")
    file = getattr(module, "__file__", None)
    digest = _sha256(file) if file else None
    return getattr(module, attr), Source(name, module_name, str(Path(file).resolve())
                                         if file else None, digest)


def _sha256(path: str) -> str:
    return hashlib.sha256(Path(path).read_bytes()).hexdigest()


def check_same(stored: dict[str, Any] | None, now: Source, what: str) -> None:
    """A resume or replay runs the code that made the run, or is refused in one line."""
    if not stored or stored.get("sha256") in (None, now.sha256):
        return
    raise InputError(f"{what}: {now.name} is not the code that made it (module "
                     f"{now.module} at {now.file} has changed since: sha256 "
                     f"{str(stored['sha256'])[:12]} then, {str(now.sha256)[:12]} now)")
