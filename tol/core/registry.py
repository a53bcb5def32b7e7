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
import re
import sys
from collections.abc import Callable, Iterator, Mapping
from dataclasses import dataclass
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


@dataclass(frozen=True)
class Builtin:
    """A part of tol's own, declared without importing its code: ``code`` is where it is
    (``"module:attr"``, imported on the registry's first lookup of its name), ``settings``
    the node of its own ``[...NAME]`` table (None: it has none) and ``about`` that table's
    help line. A settings tree lists a registry's names and tables from these alone, so
    that ``tol CMD --help`` loads none of the parts' libraries."""

    code: str
    settings: type | None = None
    about: str = ""


class Registry(Mapping[str, Any]):
    """Where the parts of one kind are found by name: tol's own, declared as ``builtins``
    (name: :class:`Builtin`, or its ``"module:attr"`` alone) and imported on first lookup,
    parts registered at run time (:meth:`register`: a notebook trying one out), and any
    ``module:name`` of the user's, loaded and recorded the one way every part is
    (:func:`load_user`) and held to the kind's ``contract`` (a function naming what a
    loaded object lacks, or None; by default: callable).

    As a mapping it holds tol's parts by name: the declared ones in their order, then the
    registered ones. Its names, membership and tables need no import."""

    def __init__(self, kind: str, contract: Callable[[Any], str | None] | None = None,
                 builtins: Mapping[str, Builtin | str] | None = None,
                 default: str | None = None) -> None:
        self.kind = kind
        self.default = default  # the part a setting of this kind names unless told
        self._declared = {name: b if isinstance(b, Builtin) else Builtin(b)
                          for name, b in (builtins or {}).items()}
        self._builtin: dict[str, Any] = {}
        self._contract = contract or _callable

    def __getitem__(self, name: str) -> Any:
        if name not in self._builtin and name in self._declared:
            module, _, attr = self._declared[name].code.partition(":")
            self._builtin[name] = getattr(importlib.import_module(module), attr)
        return self._builtin[name]

    def __contains__(self, name: object) -> bool:
        return name in self._declared or name in self._builtin

    def __iter__(self) -> Iterator[str]:
        return iter(self.names())

    def __len__(self) -> int:
        return len(self.names())

    def tables(self) -> dict[str, tuple[type, str]]:
        """The declared parts that have a settings table: name: (node, help line)."""
        return {name: (b.settings, b.about) for name, b in self._declared.items()
                if b.settings is not None}

    def register(self, name: str) -> Callable[[Any], Any]:
        """``@REGISTRY.register("name")`` on a part of a notebook's or a test's, found by
        name from then on like tol's own."""
        def add(obj: Any) -> Any:
            if name in self:
                raise InputError(f"{self.kind} {name!r} is registered twice")
            self._builtin[name] = obj
            return obj
        return add

    def unregister(self, name: str) -> None:
        """Forget a registered part (a notebook or a test that tried one out)."""
        self._declared.pop(name, None)
        self._builtin.pop(name, None)

    def names(self) -> tuple[str, ...]:
        """tol's names: the declared ones in order, then those registered."""
        return tuple(dict.fromkeys([*self._declared, *self._builtin]))

    def check(self, name: str) -> None:
        """A known built-in or a well-formed ``module:name``, else one line naming both."""
        check_name(name, self.kind, self.names())

    def resolve(self, name: str) -> tuple[Any, Source]:
        """The part ``name`` means and its record; one line if it is unknown, does not
        load or breaks the kind's contract."""
        self.check(name)
        if name in self:
            return self[name], builtin(name)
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
