"""What a learner is, and which ones tol has: the ask/tell contract shared by every
learner, the settings table of each of tol's own (``[learning.bo]``, ...) and the
registry that finds them by name (:data:`LEARNERS`), all without numpy, so that the
settings trees and every command's help read them light.

A learner works in the unit cube [0, 1]^dim and maximises. ``ask()`` returns its
next batch (one row per parameter vector: BO's batch size, an EA's generation);
``tell(x, y)`` reports the fitness of rows of that batch, in order (a prefix is fine at
the end of a budget). Every random choice derives from the seed and the learner's
own history, so the same seed and the same fitness values give the same run, and an
learner is rebuilt from stored trials by replaying them (:func:`replay`).
"""

from __future__ import annotations

import inspect
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, Literal, Protocol

from tol.core.errors import InputError
from tol.core.registry import Builtin, Registry
from tol.core.settings import ConfigError, Node, setting

if TYPE_CHECKING:
    import numpy as np

MAX_BUDGET = 100_000  # evaluations of one run; BO's exact GP would need tens of GB beyond


class Learner(Protocol):
    """A learner: anything with ask/tell over the unit cube (what LEARNERS holds)."""

    dim: int

    @property
    def phase(self) -> str:
        """What produces the next batch, the label of its trials (the BEA's: its phase's
        learner, "BO" or "EA")."""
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


# -- tol's own learners: their [learning.NAME] tables, then the registry ----------------


@dataclass(frozen=True)
class BEAConfig(Node):
    """The BEA's switch from BO to the ES and its K-means transfer."""

    switch: Literal["evaluations", "gain"] = setting(
        "evaluations", "switch rule: after switch_after evaluations, or when BO's gain per "
        "second falls below the EA's expected gain")
    switch_after: int = setting(300, "BO evaluations before the switch (the most, with "
                                "'gain')", low=1, high=MAX_BUDGET)
    top_fraction: float = setting(0.5, "share of BO's best samples that K-means clusters",
                                  positive=True, high=1.0)
    window: int = setting(30, "gain switch: evaluations over which BO's recent gain is "
                          "measured", low=1, high=1000)
    ea_efficiency: float = setting(0.5, "gain switch: the EA's expected gain per evaluation "
                                   "as a share of BO's", positive=True, high=100.0)
    min_bo: int = setting(50, "gain switch: BO evaluations before it may fire", low=1,
                          high=MAX_BUDGET)


@dataclass(frozen=True)
class BOConfig(Node):
    """Bayesian optimisation: the GP surrogate and GP-UCB's acquisition."""

    length_scale: float = setting(0.2, "Matern 5/2 length scale, in units of the unit cube",
                                  positive=True, low=1e-3, high=1e3)
    variance: float = setting(1.0, "kernel signal variance (of the standardised data)",
                              positive=True, low=1e-3, high=1e3)
    noise: float = setting(0.01, "observation noise variance", positive=True, low=1e-6,
                           high=1e2)
    normalize: bool = setting(True, "standardise the observations before the kernel applies")
    initial_samples: int = setting(10, "Latin-hypercube samples before the GP chooses", low=1,
                                  high=10_000)
    delta: float = setting(0.1, "confidence parameter of Limbo's kappa schedule",
                           positive=True, high=1.0)
    kappa: float | Literal["limbo"] = setting(
        "limbo", "GP-UCB exploration weight: a number, or 'limbo' for Limbo's schedule "
        "sqrt(2 log(n^(d/2+2) pi^2 / (3 delta)))", low=0.0, high=1e3)
    candidates: int = setting(1000, "random candidates scored per ask", low=1, high=10_000)
    refine: int = setting(5, "gradient-ascent starts, from the best candidates", low=1,
                         high=1000)
    refine_iterations: int = setting(40, "gradient-ascent steps per start", low=0,
                                    high=10_000)
    batch: int = setting(1, "points per ask (kriging believer beyond the first)", low=1,
                        high=1000)


@dataclass(frozen=True)
class CMAESConfig(Node):
    """CMA-ES (pycma): its step size and population."""

    sigma0: float = setting(0.25, "initial step size, in units of the unit cube (pycma "
                            "advises a quarter of the domain)", positive=True, high=1.0)
    population: int = setting(0, "points per generation (0: pycma's 4 + 3 ln n)", low=0,
                              high=10_000)


@dataclass(frozen=True)
class EAConfig(Node):
    """The evolution strategy and its gain control."""

    population: int = setting(10, "individuals per generation", low=2, high=10_000)
    tournament: int = setting(2, "entrants per tournament", low=1)
    mutation_rate: float = setting(0.8, "probability that a child is mutated", low=0.0,
                                   high=1.0)
    elitism: int = setting(1, "population - elitism children are bred each generation; "
                           "with 'comma' survivors the elitism best parents stay", low=0)
    survivors: Literal["comma", "plus"] = setting(
        "plus", "'plus': the best of parents and children (mu + lambda), so the BEA's "
        "K-means seeds stay until a child beats them; 'comma': the elitism best parents and "
        "the children (the authors' ES)")
    sigma0: float = setting(0.1, "initial step size, in units of the unit cube", positive=True,
                            high=1.0)
    sigma_min: float = setting(1e-3, "smallest self-adapted step size", positive=True,
                               high=1.0)
    sigma_max: float = setting(0.5, "largest self-adapted step size", positive=True,
                               high=1.0)
    window: int = setting(3, "gain control: generations over which the recent gain is "
                          "measured", low=1, high=1000)
    patience: int = setting(10, "gain control: generations without a new best that make "
                            "a stall", low=1, high=10_000)
    shrink: float = setting(0.8, "gain control: factor on g when progress is fast",
                            positive=True, high=1.0)
    grow: float = setting(1.5, "gain control: factor on g after a stall", low=1.0, high=100.0)
    g_min: float = setting(0.25, "gain control: smallest step-size factor g", positive=True,
                           high=1.0)
    g_max: float = setting(2.0, "gain control: largest step-size factor g", positive=True,
                           high=100.0)

    def check(self) -> None:
        if self.tournament > self.population:
            raise ConfigError("tournament", f"must be at most population ({self.population}), "
                              f"got {self.tournament}")
        if self.elitism >= self.population:
            raise ConfigError("elitism", f"must be below population ({self.population}), "
                              f"got {self.elitism}")
        if not self.sigma_min <= self.sigma0 <= self.sigma_max:
            raise ConfigError("sigma0", f"must lie in [sigma_min, sigma_max] = "
                              f"[{self.sigma_min:g}, {self.sigma_max:g}], got {self.sigma0:g}")
        if not self.g_min <= 1.0 <= self.g_max:
            raise ConfigError("g_min", "g starts at 1, so g_min <= 1 <= g_max is needed")


# Every learner, found by name: tol's own declared here with the table each is built with
# (the code is imported on first lookup), and any ``module:Class`` of the user's. A
# built-in's class attributes say what every list of learners shows and how it is built:
# ``colour`` (figures), ``cost`` (relative cost per evaluation: comparisons start the
# costliest runs first), ``uses`` (other learners whose tables it is built with too) and
# ``from_settings(dim, seed, settings, initial, record)``, ``settings`` holding exactly
# those tables by name. A new built-in is a module in tol.learn.learners with its settings
# node above, declared here (the order is that of the tables and lists).
LEARNERS = Registry("learner", _learner_contract, builtins={
    "bo": Builtin("tol.learn.learners.bo:BayesianOptimizer", BOConfig,
                  "BO, alone and as the BEA's first phase"),
    "ea": Builtin("tol.learn.learners.ea:EvolutionStrategy", EAConfig,
                  "the ES, alone and as the BEA's second phase"),
    "bea": Builtin("tol.learn.learners.bea:BEA", BEAConfig, "the BEA's switch and transfer"),
    "cmaes": Builtin("tol.learn.learners.cmaes:CMAES", CMAESConfig, "CMA-ES"),
})


class ReplayMismatch(InputError):
    """Stored trials that this learner (with this seed and configuration) did not ask."""


def replay(opt: Learner, x: np.ndarray, y: np.ndarray,
           atol: float = 1e-9) -> tuple[int, np.ndarray | None]:
    """Feed stored (x, y) through ask/tell; returns how many were consumed and, when the
    stored trials end inside a batch (the process died mid-batch), that batch as asked.

    The stored trials must be the ones the learner asks for. The cut batch is handed
    back rather than asked again, since a learner need not give the same batch twice;
    the caller runs what is left of it.
    """
    import numpy as np  # here: the registry above is read by every --help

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
            raise ReplayMismatch(f"stored trial {done} is not what the learner asks for: "
                                 "the seed or the configuration differ from the run's")
        if k < len(batch):
            return done, batch  # a partial batch: the caller runs the rest of it
        opt.tell(x[done:done + k], y[done:done + k])
        done += k
    return done, None
