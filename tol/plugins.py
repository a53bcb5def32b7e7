"""Parts a researcher replaces from their own code: found by name, recorded exactly.

A learner, a task or a terrain is either a built-in name (``"bea"``, ``"directed"``,
``"hills"``) or ``"module:name"``: ``name`` in the Python module ``module``, which is
imported from ``sys.path`` with the folder the command runs in first, as ``python -m``
would. What ran is recorded as a :class:`Source`: the name and, for user code, the
module's file and the SHA-256 of its contents, and the same of every module of the user's
it brings with it (a helper it imports, at import time or referenced from its names), so
a stored run says which code made it, and a resume or replay with code that changed or
vanished since is refused in one line.
"""

from __future__ import annotations

import hashlib
import importlib
import os
import pkgutil
import re
import site
import sys
import sysconfig
from collections.abc import Callable, Iterable, Iterator, Mapping
from contextlib import contextmanager
from contextvars import ContextVar
from dataclasses import asdict, dataclass
from functools import cache
from pathlib import Path
from types import ModuleType
from typing import Any, TypeVar

from tol.errors import InputError

T = TypeVar("T")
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


class Registry(Mapping[str, Any]):
    """Where the parts of one kind are found by name: tol's own, registered by a decorator
    in the part's own module, and any ``module:name`` of the user's, loaded and recorded
    the one way every part is (:func:`load_user`) and held to the kind's ``contract``
    (a function naming what a loaded object lacks, or None; by default: callable).

    As a mapping it holds the registered parts by name, in the order they were
    registered. With ``package``, those are the parts registered by the modules of that
    package, each imported on the registry's first lookup: a new built-in is one new file
    there, listed nowhere else."""

    def __init__(self, kind: str, contract: Callable[[Any], str | None] | None = None,
                 package: str | None = None) -> None:
        self.kind = kind
        self._builtin: dict[str, Any] = {}
        self._contract = contract or _callable
        self._package = package

    def _found(self) -> dict[str, Any]:
        """The registered parts, after importing the package's modules (once)."""
        if self._package is not None:
            package, self._package = self._package, None
            root = importlib.import_module(package)
            for info in sorted(pkgutil.iter_modules(root.__path__), key=lambda m: m.name):
                importlib.import_module(f"{package}.{info.name}")
        return self._builtin

    def __getitem__(self, name: str) -> Any:
        return self._found()[name]

    def __iter__(self) -> Iterator[str]:
        return iter(self._found())

    def __len__(self) -> int:
        return len(self._found())

    def register(self, name: str) -> Callable[[Any], Any]:
        """``@REGISTRY.register("name")`` on a built-in part."""
        def add(obj: Any) -> Any:
            if name in self._builtin:
                raise InputError(f"{self.kind} {name!r} is registered twice")
            self._builtin[name] = obj
            return obj
        return add

    def unregister(self, name: str) -> None:
        """Forget a registered part (a notebook or a test that tried one out)."""
        self._found().pop(name, None)

    def names(self) -> tuple[str, ...]:
        """The registered names, in the order they were registered."""
        return tuple(self._found())

    def check(self, name: str) -> None:
        """A known built-in or a well-formed ``module:name``, else one line naming both."""
        check_name(name, self.kind, self.names())

    def resolve(self, name: str) -> tuple[Any, Source]:
        """The part ``name`` means and its record; one line if it is unknown, does not
        load or breaks the kind's contract."""
        self.check(name)
        if name in self._found():
            return self._builtin[name], builtin(name)
        obj, source = load_user(name, self.kind)
        if problem := self._contract(obj):
            raise InputError(f"{self.kind} {name}: {source.module}.{name.partition(':')[2]} "
                             f"{problem}")
        return obj, source


def call_user(what: str, fn: Callable[..., T], *args: Any,
              error: type[InputError] = InputError, failed: str = "failed",
              **kwargs: Any) -> T:
    """Call code of the user's, which ``what`` names ("learner m:C, in ask()"): whatever it
    raises, a ``sys.exit`` too, is one line of ``error`` naming it, and a change of the
    working folder is undone, so that outputs given as relative paths land where the user
    named them, and NumPy's global random state is put back, so a part that seeds or draws
    from it cannot change what the next part draws. Ctrl-C (KeyboardInterrupt) stops tol
    as it always does."""
    import numpy as np

    cwd, state = os.getcwd(), np.random.get_state()
    try:
        return fn(*args, **kwargs)
    except KeyboardInterrupt:
        raise
    except SystemExit as e:  # a part must not end tol, quietly or with any status
        raise error(f"{what} called sys.exit({e.code!r})") from None
    except BaseException as e:  # the user's code: whatever it raises is theirs
        raise error(f"{what} {failed} ({type(e).__name__}: {e})") from None
    finally:
        if os.getcwd() != cwd:
            os.chdir(cwd)
        np.random.set_state(state)


def _callable(obj: Any) -> str | None:
    return None if callable(obj) else f"is not callable (it is a {type(obj).__name__})"


# module name -> the user modules its first import brought (a later import brings none)
_IMPORTED: dict[str, frozenset[str]] = {}


def load_user(name: str, kind: str) -> tuple[Any, Source]:
    """The object ``module:Name`` points at and where it came from; one line if the
    module does not import or has no such name."""
    module_name, _, attr = name.partition(":")
    cwd = os.getcwd()
    if cwd not in sys.path:
        sys.path.insert(0, cwd)
    before = set(sys.modules)
    module = call_user(f"{kind} {name}: module {module_name!r}", importlib.import_module,
                       module_name, failed="does not import")
    _IMPORTED.setdefault(module_name, frozenset(set(sys.modules) - before - {module_name}))
    if not hasattr(module, attr):
        raise InputError(f"{kind} {name}: module {module_name!r} has no {attr!r}")
    file = getattr(module, "__file__", None)
    digest = _sha256(file) if file else None
    return getattr(module, attr), Source(name, module_name, str(Path(file).resolve())
                                         if file else None, digest, helpers_of(module))


@cache
def _installation() -> tuple[Path, ...]:
    """Where Python, its packages and tol itself live: code there is recorded by the
    package versions, not by hash."""
    roots = {sys.prefix, sys.base_prefix, sys.exec_prefix, site.getusersitepackages(),
             *sysconfig.get_paths().values(), str(Path(__file__).resolve().parent)}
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
