"""The ask/tell contract shared by every optimiser.

An optimiser works in the unit cube [0, 1]^dim and maximises. ``ask()`` returns its
next batch (one row per parameter vector: BO's batch size, an EA's generation);
``tell(x, y)`` reports the fitness of rows of that batch, in order (a prefix is fine at
the end of a budget). Every random choice derives from the seed and the optimiser's
own history, so the same seed and the same fitness values give the same run, and an
optimiser is rebuilt from stored trials by replaying them (:func:`replay`).
"""

from __future__ import annotations

import inspect
from typing import Any, Protocol

import numpy as np

from tol.core.errors import InputError
from tol.core.registry import Registry

MAX_BUDGET = 100_000  # evaluations of one run; BO's exact GP would need tens of GB beyond


class Learner(Protocol):
    """A learner: anything with ask/tell over the unit cube (what LEARNERS holds)."""

    dim: int

    @property
    def phase(self) -> str:
        """What produces the next batch: "BO" or "EA"."""
        ...

    def ask(self) -> np.ndarray: ...

    def tell(self, x: np.ndarray, y: np.ndarray,
             sim_seconds: np.ndarray | None = None) -> None:
        """Fitness of rows of the last batch; ``sim_seconds`` is their simulation time."""
        ...

    def best(self) -> tuple[np.ndarray, float]: ...


def _learner_contract(obj: Any) -> str | None:
    """What a user's learner lacks: it is a class with ask, tell and best."""
    if not inspect.isclass(obj):
        return "is not a class"
    missing = [m for m in ("ask", "tell", "best") if not callable(getattr(obj, m, None))]
    if missing:
        return (f"has no {', '.join(missing)} method (a learner implements ask, tell and "
                "best)")
    return None


# Every learner, found by name. A built-in is a class in a module of tol.learn.learners,
# registered there with ``@LEARNERS.register(name)``; its class attributes say what every
# list of learners shows and how it is built: ``colour`` (figures), ``cost`` (relative
# cost per evaluation: comparisons start the costliest runs first), ``settings`` (its node, the
# ``[learning.NAME]`` table) with ``about`` (that table's help line), ``uses`` (other
# learners whose tables it is built with too) and
# ``from_settings(dim, seed, settings, initial, record)``, ``settings`` holding exactly
# those tables by name.
LEARNERS = Registry("learner", _learner_contract, package="tol.learn.learners")


class ReplayMismatch(InputError):
    """Stored trials that this optimiser (with this seed and configuration) did not ask."""


def replay(opt: Learner, x: np.ndarray, y: np.ndarray,
           atol: float = 1e-9) -> tuple[int, np.ndarray | None]:
    """Feed stored (x, y) through ask/tell; returns how many were consumed and, when the
    stored trials end inside a batch (the process died mid-batch), that batch as asked.

    The stored trials must be the ones the optimiser asks for. The cut batch is handed
    back rather than asked again, since a learner need not give the same batch twice;
    the caller runs what is left of it.
    """
    done = 0
    while done < len(x):
        fast = getattr(opt, "absorb", None)
        if fast is not None:
            taken = fast(x[done:], y[done:])
            if taken:
                done += taken
                continue
        batch = opt.ask()
        k = min(len(batch), len(x) - done)
        if not np.allclose(batch[:k], x[done:done + k], rtol=0, atol=atol):
            raise ReplayMismatch(f"stored trial {done} is not what the optimiser asks for: "
                                 "the seed or the configuration differ from the run's")
        if k < len(batch):
            return done, batch  # a partial batch: the caller runs the rest of it
        opt.tell(x[done:done + k], y[done:done + k])
        done += k
    return done, None
