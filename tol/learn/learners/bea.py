"""The Bayesian-Evolutionary Algorithm: BO, a switch, a K-means transfer, then the ES.

1. BO (:mod:`tol.learn.learners.bo`) from the start.
2. The switch. ``switch="evaluations"`` (the default, as in the paper) switches after
   ``switch_after`` = 300 evaluations. ``switch="gain"`` switches earlier when BO stops
   paying for its time: over the last ``window`` evaluations BO's gain per second (best
   fitness gained / (simulation + learner seconds)) is compared with what the EA is
   expected to make, G_EA = ``ea_efficiency`` x BO's average gain per evaluation since
   its initial design / the simulation seconds of one evaluation (an EA costs nothing
   but its trials). BO switches when its gain falls below G_EA, and after
   ``switch_after`` at the latest. Time is measured, so this mode is not reproducible
   bit for bit; the switch point is recorded with the run.
3. The transfer: K-means (scikit-learn, K = the EA's population) over the top 50 % of the
   BO samples; the best sample of each cluster enters the EA's initial population with
   its known fitness (no re-evaluation), so the population is good and diverse.
4. The ES (:mod:`tol.learn.learners.ea`) to the end of the budget.
"""

from __future__ import annotations

import math
import time
from collections.abc import Mapping
from typing import Any

import numpy as np

from tol.learn.base import BEAConfig, BOConfig, EAConfig
from tol.learn.learners.bo import BayesianOptimizer
from tol.learn.learners.ea import EvolutionStrategy


def transfer(x: np.ndarray, y: np.ndarray, k: int, top_fraction: float = 0.5,
             seed: int = 0) -> tuple[np.ndarray, np.ndarray]:
    """The best sample of each of ``k`` K-means clusters of the top samples."""
    from sklearn.cluster import KMeans  # here: scikit-learn takes a second to import

    n_top = max(1, math.ceil(top_fraction * len(y)))
    top = np.argsort(-y, kind="stable")[:n_top]
    k = min(k, n_top)
    labels = KMeans(n_clusters=k, n_init=10, random_state=seed).fit(x[top]).labels_
    chosen = []
    for c in range(k):
        members = top[labels == c]
        chosen.append(members[np.argmax(y[members])])
    chosen = np.array(sorted(chosen, key=lambda i: -y[i]))
    return x[chosen].copy(), y[chosen].copy()


class BEA:
    """BO, then the ES seeded by a K-means transfer; ask/tell."""

    name = "bea"
    colour = "tab:red"
    cost = 2
    uses = ("bo", "ea")
    starts_as = "bo"  # its BO phase asks what BO alone asks: a stored BO run is its start

    def __init__(self, dim: int, seed: int = 0, config: BEAConfig | None = None,
                 bo: BOConfig | None = None, ea: EAConfig | None = None,
                 switch_at: int | None = None, initial: np.ndarray | None = None) -> None:
        """``switch_at`` replays a recorded switch point (for resuming a run); ``initial``
        points (inherited weights) open BO's initial design."""
        self.dim, self.seed = dim, seed
        self.config = config or BEAConfig()
        self.ea_config = ea or EAConfig()
        self.bo = BayesianOptimizer(dim, seed, bo, initial=initial)
        self.ea: EvolutionStrategy | None = None
        self.switch_at: int | None = None
        self._forced_switch = switch_at
        self._times: list[float] = []  # seconds per BO evaluation (simulation + learner)
        self._sim_seconds: list[float] = []
        self._best: list[float] = []
        self._opt_clock = 0.0

    @classmethod
    def from_settings(cls, dim: int, seed: int, settings: Mapping[str, Any],
                      initial: np.ndarray | None = None,
                      record: dict[str, Any] | None = None) -> BEA:
        """A stored run's record replays its switch point (the gain rule is timed)."""
        return cls(dim, seed, settings["bea"], settings["bo"], settings["ea"],
                   switch_at=(record or {}).get("switch_at"), initial=initial)

    @staticmethod
    def describe(settings: Mapping[str, Any]) -> str:
        """The switch in words, as tables and reports name it."""
        b = settings["bea"]
        if b.switch == "evaluations":
            return f"the BEA switches after {b.switch_after} evaluations"
        earliest = max(b.min_bo, settings["bo"].initial_samples + b.window)
        return (f"the BEA switches when BO's gain over its last {b.window} evaluations falls "
                f"below the ES's expected gain ({earliest} evaluations at the earliest, "
                f"{b.switch_after} at the latest)")

    @staticmethod
    def prefix(settings: Mapping[str, Any], fitness: list[float], seconds: list[float],
               sim_seconds: list[float]) -> tuple[int | None, dict[str, Any]]:
        """How many of a stored BO run's trials are this run's (None: all of them, the
        run ends before the switch) and the record the run has then (its switch point)."""
        at = switch_point(settings["bea"], settings["bo"].initial_samples, fitness, seconds,
                          sim_seconds)
        return at, ({"switch_at": at} if at is not None else {})

    @property
    def phase(self) -> str:
        return BayesianOptimizer.phase if self.ea is None else EvolutionStrategy.phase

    def record(self) -> dict[str, Any]:
        """Where the run switched from BO to the ES (stored with the run)."""
        return {} if self.switch_at is None else {"switch_at": self.switch_at}

    @property
    def active(self) -> BayesianOptimizer | EvolutionStrategy:
        return self.bo if self.ea is None else self.ea

    def ask(self) -> np.ndarray:
        t = time.perf_counter()
        try:
            batch = self.active.ask()
            if self.ea is None:  # never let BO ask past the switch
                batch = batch[: max(1, self.config.switch_after - self.bo.n)]
            return batch
        finally:
            self._opt_clock += time.perf_counter() - t

    def tell(self, x: np.ndarray, y: np.ndarray, sim_seconds: np.ndarray | None = None) -> None:
        t = time.perf_counter()
        self.active.tell(x, y)
        if self.ea is None:
            self._account(np.atleast_1d(y), sim_seconds, time.perf_counter() - t)
            if self._should_switch():
                self._switch()

    def absorb(self, x: np.ndarray, y: np.ndarray) -> int:
        """Stored BO-phase trials go straight into BO (exact; see BayesianOptimizer)."""
        if self.ea is not None:
            return 0
        limit = self._forced_switch if self._forced_switch is not None else \
            self.config.switch_after
        k = min(len(x), max(limit - self.bo.n, 0))
        if k:
            self.bo.absorb(x[:k], y[:k])
            for yi in y[:k]:
                self._push_best(float(yi))
        if self._should_switch():
            self._switch()
        return k

    def best(self) -> tuple[np.ndarray, float]:
        return self.active.best()

    def _account(self, y: np.ndarray, sim_seconds: np.ndarray | None, tell_time: float) -> None:
        n = len(y)
        opt = (self._opt_clock + tell_time) / n
        self._opt_clock = 0.0
        sims = np.zeros(n) if sim_seconds is None else np.atleast_1d(sim_seconds)
        for yi, si in zip(y, sims, strict=True):
            self._push_best(float(yi))
            self._sim_seconds.append(float(si))
            self._times.append(float(si) + opt)

    def _push_best(self, y: float) -> None:
        self._best.append(max(y, self._best[-1]) if self._best else y)

    def _should_switch(self) -> bool:
        if self._forced_switch is not None:
            return self.bo.n >= self._forced_switch
        return should_switch(self.config, self.bo.config.initial_samples, self.bo.n,
                             self._best, self._times, self._sim_seconds)

    def _switch(self) -> None:
        c = self.config
        x0, y0 = transfer(self.bo.gp.x, self.bo.gp.y, self.ea_config.population,
                          c.top_fraction, self.seed)
        self.ea = EvolutionStrategy(self.dim, self.seed, self.ea_config, population=(x0, y0))
        self.switch_at = self.bo.n


def should_switch(c: BEAConfig, initial_samples: int, n: int, best: list[float],
                  seconds: list[float], sim_seconds: list[float]) -> bool:
    """The switch rule after ``n`` BO evaluations: ``best`` so far, and each evaluation's
    seconds (simulation plus learner) and simulation seconds."""
    if n >= c.switch_after:
        return True
    if c.switch != "gain" or n < max(c.min_bo, initial_samples + c.window) \
            or len(seconds) < c.window:
        return False
    return gain_switch(best, seconds, sim_seconds, initial_samples, c.window, c.ea_efficiency)


def switch_point(c: BEAConfig, initial_samples: int, fitness: list[float],
                 seconds: list[float], sim_seconds: list[float]) -> int | None:
    """Where the BEA would switch, given a BO run's stored trials (fitness and costs in
    order): the BEA's BO phase asks exactly what BO alone asks, so a stored BO run is the
    BEA's first phase, and the rule replayed on its measured costs decides as it would
    have. None when the run ends first."""
    best: list[float] = []
    for n, y in enumerate(fitness, 1):
        best.append(max(y, best[-1]) if best else y)
        if should_switch(c, initial_samples, n, best, seconds[:n], sim_seconds[:n]):
            return n
    return None


def gain_switch(best: list[float], seconds: list[float], sim_seconds: list[float],
                initial_samples: int, window: int, ea_efficiency: float) -> bool:
    """Whether BO's recent gain per second is below the EA's expected gain per second."""
    n = len(best)
    recent = (best[-1] - best[-1 - window]) / max(sum(seconds[-window:]), 1e-12)
    start = min(initial_samples, n - 1)
    per_eval = (best[-1] - best[start]) / max(n - 1 - start, 1)
    sim = float(np.mean(sim_seconds)) if sim_seconds else 0.0
    if sim <= 0.0:
        return False
    return recent <= ea_efficiency * per_eval / sim  # equal gains: the cheaper EA wins
