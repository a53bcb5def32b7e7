"""The learners, found by name: tol's own and any class of the user's.

The registry is :data:`tol.learn.base.LEARNERS`, where tol's own are declared with their
settings tables (their attributes are listed there); a lookup imports the learner's
module. Every choice list (the configuration's ``[learning.NAME]`` tables, the CLI's
choices, a comparison's columns) is derived from it, and code that treats learners
differently asks their attributes (``starts_as``, ``describe``), never their names.

A learner of the user's own is ``learning.learner = "module:Class"``, built as
``Class(dim, seed, **options)`` with ``options`` the ``[learning.options]`` table (and
``initial=`` inherited weights, if its ``__init__`` takes that keyword). It implements
``ask()`` (rows in the unit cube), ``tell(x, y, sim_seconds=None)`` and ``best()``;
``record()`` (a JSON-able dict stored with the run) and ``phase`` (a short label stored
with each trial) are optional. Its points are checked on every ask.
"""

from __future__ import annotations

import inspect
import json
import math
from collections.abc import Mapping
from dataclasses import dataclass
from numbers import Real
from typing import Any

import numpy as np

from tol.core.errors import InputError
from tol.core.provenance import Source, builtin
from tol.core.registry import call_user
from tol.learn.base import LEARNERS, Learner

USER_COLOURS = ("tab:brown", "tab:pink", "tab:olive", "tab:cyan", "tab:gray")
PHASE_LENGTH = 8  # characters of a phase label the trials table keeps


class LearnerError(InputError):
    """A learner that broke the ask/tell contract (points outside the cube, say)."""


def colour(name: str) -> str:
    """The figures' colour of a learner: its own, or one of a fixed cycle for user code."""
    if (cls := LEARNERS.get(name)) is not None:
        return cls.colour
    return USER_COLOURS[sum(map(ord, name)) % len(USER_COLOURS)]


def cost(name: str) -> int:
    """Relative cost per evaluation (comparisons start the costliest runs first)."""
    cls = LEARNERS.get(name)
    return cls.cost if cls is not None else 0


def tables_of(name: str, tables: Mapping[str, Any]) -> dict[str, Any]:
    """The ``[learning.X]`` tables a built-in learner is built with: its own and those of
    the learners it ``uses`` (the BEA: its own, BO's and the ES's)."""
    cls = LEARNERS.get(name)
    return {} if cls is None else {n: tables[n] for n in (name, *cls.uses)}


def describe(name: str, tables: Mapping[str, Any]) -> str:
    """What a table says of a learner's settings beyond the shared ones (the BEA's switch),
    or an empty string."""
    cls = LEARNERS.get(name)
    say = getattr(cls, "describe", None)
    return say(tables_of(name, tables)) if say is not None else ""


@dataclass(frozen=True)
class Resolved:
    """A learner ready to build, and the code it comes from."""

    name: str
    cls: type
    source: Source
    user: bool

    def build(self, dim: int, seed: int, tables: Mapping[str, Any], options: dict[str, Any],
              initial: np.ndarray | None = None,
              record: dict[str, Any] | None = None) -> Learner:
        """The learner for ``dim`` parameters: a built-in from its ``[learning.X]``
        ``tables``, the user's from ``options``."""
        if not self.user:
            return self.cls.from_settings(dim, seed, tables_of(self.name, tables), initial,
                                          record)
        kwargs = dict(options)
        if initial is not None and "initial" in _parameters(self.cls):
            kwargs["initial"] = initial
        inner = call_user(f"learner {self.name}", self.cls, dim, seed, error=LearnerError,
                          failed="failed while being built", **kwargs)
        return UserLearner(inner, self.name, dim)


def resolve(name: str) -> Resolved:
    """The learner a name means; one line if it is unknown or its code does not load."""
    if (cls := LEARNERS.get(name)) is not None:
        return Resolved(name, cls, builtin(name), False)
    try:
        obj, source = LEARNERS.resolve(name)
    except InputError as e:
        raise LearnerError(str(e)) from None
    return Resolved(name, obj, source, True)


def check_options(resolved: Resolved, options: dict[str, Any]) -> None:
    """``Class(dim, seed, **options)`` must bind, before any trial runs."""
    if not resolved.user:
        return
    try:
        inspect.signature(resolved.cls).bind(1, 0, **options)
    except TypeError as e:
        raise LearnerError(f"learner {resolved.name} cannot be built as "
                           f"{resolved.cls.__name__}(dim, seed, **learning.options): {e}") from None


def _parameters(cls: type) -> set[str]:
    try:
        return set(inspect.signature(cls).parameters)
    except (TypeError, ValueError):
        return set()


class UserLearner:
    """A user's learner behind the checks the loop relies on: every call is one line naming
    the learner if it raises (or exits); every ask is a real (batch, dim) array inside the
    unit cube; ``tell`` gets copies, so a learner that writes into them cannot change the
    stored trials; ``best`` is a point of the cube with a number; ``record`` is JSON."""

    def __init__(self, inner: Any, name: str, dim: int) -> None:
        self.inner, self.name, self.dim = inner, name, dim

    def _call(self, method: str, *args: Any, **kwargs: Any) -> Any:
        return call_user(f"learner {self.name}, in {method}(),", getattr(self.inner, method),
                         *args, error=LearnerError, **kwargs)

    def _problem(self, method: str, what: str) -> LearnerError:
        return LearnerError(f"learner {self.name}: {method}() returned {what}")

    @property
    def phase(self) -> str:
        label = getattr(self.inner, "phase", "user")
        return str(label)[:PHASE_LENGTH] if label else "user"

    def _points(self, method: str, value: Any) -> np.ndarray:
        raw = np.asarray(value)
        if np.iscomplexobj(raw):
            raise self._problem(method, "complex numbers, not points of the unit cube")
        try:
            return raw.astype(float)
        except (TypeError, ValueError) as e:
            raise self._problem(method, f"something other than numbers ({e})") from None

    def ask(self) -> np.ndarray:
        x = self._points("ask", self._call("ask"))
        if x.ndim == 1:
            x = x[None, :]
        if x.ndim != 2 or x.shape[1] != self.dim or len(x) == 0:
            raise self._problem("ask", f"shape {x.shape}, not (batch, {self.dim})")
        if not np.isfinite(x).all() or (x < 0).any() or (x > 1).any():
            raise self._problem("ask", "points outside the unit cube [0, 1]")
        return x

    def tell(self, x: np.ndarray, y: np.ndarray, sim_seconds: np.ndarray | None = None) -> None:
        self._call("tell", x.copy(), y.copy(),
                   sim_seconds=None if sim_seconds is None else np.array(sim_seconds))

    def best(self) -> tuple[np.ndarray, float]:
        got = self._call("best")
        if not isinstance(got, tuple | list) or len(got) != 2:
            raise self._problem("best", f"{type(got).__name__}, not (weights, fitness)")
        x = self._points("best", got[0])
        if x.shape != (self.dim,):
            raise self._problem("best", f"weights of shape {x.shape}, not ({self.dim},)")
        if not np.isfinite(x).all() or (x < 0).any() or (x > 1).any():
            raise self._problem("best", "weights outside the unit cube [0, 1]")
        y = got[1]
        if isinstance(y, bool) or not isinstance(y, Real | np.floating | np.integer) \
                or math.isnan(float(y)):
            raise self._problem("best", f"fitness {y!r}, not a number")
        return x, float(y)

    def record(self) -> dict[str, Any]:
        if not callable(getattr(self.inner, "record", None)):
            return {}
        got = self._call("record")
        try:
            if not isinstance(got, dict):
                raise TypeError(f"a {type(got).__name__}, not a dict")
            json.dumps(got, allow_nan=False)
        except (TypeError, ValueError) as e:
            raise self._problem("record", f"what cannot be stored as JSON ({e})") from None
        return dict(got)
