"""Parts a researcher replaces from their own code, found by name on one registry each.

A learner, a task or a terrain is either a built-in name (``"bea"``, ``"directed"``,
``"hills"``) or ``"module:name"``: ``name`` in the Python module ``module``, which is
imported from ``sys.path`` with the folder the command runs in first, as ``python -m``
would. What was loaded is recorded by :mod:`tol.core.provenance` (the module's file, its
hash and those of the helpers it brings), so a stored run says which code made it.
"""

from __future__ import annotations

import importlib
import os
import pkgutil
import re
import sys
from collections.abc import Callable, Iterator, Mapping
from typing import Any, TypeVar

from tol.core.errors import InputError
from tol.core.provenance import Source, builtin, user_source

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
                 package: str | None = None, default: str | None = None) -> None:
        self.kind = kind
        self.default = default  # the part a setting of this kind names unless told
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
    if not hasattr(module, attr):
        raise InputError(f"{kind} {name}: module {module_name!r} has no {attr!r}")
    return getattr(module, attr), user_source(name, module,
                                              set(sys.modules) - before - {module_name})
