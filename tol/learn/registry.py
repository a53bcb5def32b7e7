"""The learners, found by name: tol's own and any class of the user's.

A built-in learner is one class (the ask/tell contract of :mod:`tol.learn.base`) with
its settings node under ``[learning.NAME]`` and a line in :data:`BUILTIN`; its class
attributes give what every list of learners shows (``name``, the figures' ``colour``,
a relative ``cost`` per evaluation that orders comparison runs, the costliest first) and
``from_settings`` builds it from the ``[learning]`` table. Every choice list (the
configuration's, the CLI's, a comparison's columns) is derived from here.

A learner of the user's own is ``learning.algorithm = "module:Class"``, built as
``Class(dim, seed, **options)`` with ``options`` the ``[learning.options]`` table (and
``initial=`` inherited weights, if its ``__init__`` takes that keyword). It implements
``ask()`` (rows in the unit cube), ``tell(x, y, sim_seconds=None)`` and ``best()``;
``record()`` (a JSON-able dict stored with the run) and ``phase`` (a short label stored
with each trial) are optional. Its points are checked on every ask.
"""

from __future__ import annotations

import inspect
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from tol.errors import InputError
from tol.learn.base import Optimizer
from tol.learn.bea import BEA
from tol.learn.bo import BayesianOptimizer
from tol.learn.cmaes import CMAES
from tol.learn.ea import EvolutionStrategy
from tol.plugins import Source, builtin, check_name, is_user_name, load_user

if TYPE_CHECKING:
    from tol.learn.config import LearningConfig

BUILTIN: tuple[type, ...] = (BEA, BayesianOptimizer, EvolutionStrategy, CMAES)
LEARNERS: dict[str, type] = {cls.name: cls for cls in BUILTIN}
USER_COLOURS = ("tab:brown", "tab:pink", "tab:olive", "tab:cyan", "tab:gray")
PHASE_LENGTH = 8  # characters of a phase label the trials table keeps


class LearnerError(InputError):
    """A learner that broke the ask/tell contract (points outside the cube, say)."""


def check_learner_name(name: str) -> None:
    check_name(name, "learner", tuple(LEARNERS))


def learner_names() -> tuple[str, ...]:
    return tuple(LEARNERS)


def colour(name: str) -> str:
    """The figures' colour of a learner: its own, or one of a fixed cycle for user code."""
    if name in LEARNERS:
        return LEARNERS[name].colour
    return USER_COLOURS[sum(map(ord, name)) % len(USER_COLOURS)]


def cost(name: str) -> int:
    """Relative cost per evaluation (comparisons start the costliest runs first)."""
    return LEARNERS[name].cost if name in LEARNERS else 0


@dataclass(frozen=True)
class Resolved:
    """A learner ready to build, and the code it comes from."""

    name: str
    cls: type
    source: Source
    user: bool

    def build(self, dim: int, seed: int, learning: LearningConfig,
              initial: np.ndarray | None = None,
              record: dict[str, Any] | None = None) -> Optimizer:
        if not self.user:
            return self.cls.from_settings(dim, seed, learning, initial, record)
        kwargs = learning.own_options()
        if initial is not None and "initial" in _parameters(self.cls):
            kwargs["initial"] = initial
        try:
            inner = self.cls(dim, seed, **kwargs)
        except Exception as e:  # the user's constructor: whatever it raises is theirs
            raise LearnerError(f"learner {self.name} failed while being built "
                               f"({type(e).__name__}: {e})") from None
        return UserLearner(inner, self.name, dim)


def resolve(name: str) -> Resolved:
    """The learner a name means; one line if it is unknown or its code does not load."""
    check_learner_name(name)
    if not is_user_name(name):
        return Resolved(name, LEARNERS[name], builtin(name), False)
    obj, source = load_user(name, "learner")
    if not inspect.isclass(obj):
        raise LearnerError(f"learner {name}: {source.module}.{name.partition(':')[2]} is not "
                           "a class")
    missing = [m for m in ("ask", "tell", "best") if not callable(getattr(obj, m, None))]
    if missing:
        raise LearnerError(f"learner {name}: the class has no {', '.join(missing)} method "
                           "(a learner implements ask, tell and best)")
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
    """A user's learner behind the checks the loop relies on: every ask is a finite
    (batch, dim) array inside the unit cube, or the run fails naming the learner."""

    def __init__(self, inner: Any, name: str, dim: int) -> None:
        self.inner, self.name, self.dim = inner, name, dim

    @property
    def phase(self) -> str:
        label = getattr(self.inner, "phase", "user")
        return str(label)[:PHASE_LENGTH] if label else "user"

    def ask(self) -> np.ndarray:
        try:
            x = np.asarray(self.inner.ask(), dtype=float)
        except (TypeError, ValueError) as e:
            raise LearnerError(f"learner {self.name}: ask() did not return numbers ({e})") \
                from None
        if x.ndim == 1:
            x = x[None, :]
        if x.ndim != 2 or x.shape[1] != self.dim or len(x) == 0:
            raise LearnerError(f"learner {self.name}: ask() returned shape {x.shape}, not "
                               f"(batch, {self.dim})")
        if not np.isfinite(x).all() or (x < 0).any() or (x > 1).any():
            raise LearnerError(f"learner {self.name}: ask() returned points outside the unit "
                               "cube [0, 1]")
        return x

    def tell(self, x: np.ndarray, y: np.ndarray, sim_seconds: np.ndarray | None = None) -> None:
        self.inner.tell(x, y, sim_seconds=sim_seconds)

    def best(self) -> tuple[np.ndarray, float]:
        x, y = self.inner.best()
        return np.asarray(x, dtype=float), float(y)

    def record(self) -> dict[str, Any]:
        record = getattr(self.inner, "record", None)
        return dict(record()) if callable(record) else {}
