"""Bayesian optimisation: a GP surrogate with GP-UCB, maximised for real.

The paper used Limbo: Matern 5/2 with length scale 0.2, GP-UCB, observation noise
0.01, fixed hyperparameters, 10 random initial samples. Here the initial design is a
Latin hypercube (space filling), and the acquisition maximiser scores many candidates
at once (uniform ones and Gaussian clouds around the best observations) and then
refines the best few by gradient ascent on the analytic gradient.

The local refinement is projected gradient ascent run on all starts at once (a step
that does not improve is halved, one that does grows): scipy's L-BFGS-B spent most of
the learner's time in its own bookkeeping for these small problems.

GP-UCB's exploration weight follows Limbo: kappa = sqrt(2 log(n^(d/2 + 2) pi^2 / (3 delta)))
with delta = 0.1, unless ``kappa`` is a number. The randomness of each ask derives from the
seed and the number of observations, so an ask depends only on the data told so far:
stored trials rebuild the learner exactly, without re-running its asks.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

import numpy as np

from tol.learn.base import BOConfig
from tol.learn.gp import GaussianProcess


class BayesianOptimizer:
    """GP-UCB over the unit cube; ask/tell."""

    name = "bo"
    colour = "tab:blue"
    cost = 3  # the GP's ask grows with the data: the longest runs
    uses: tuple[str, ...] = ()
    phase = name.upper()  # the label of its trials

    def __init__(self, dim: int, seed: int = 0, config: BOConfig | None = None,
                 initial: np.ndarray | None = None) -> None:
        """``initial`` points (inherited weights, say) open the initial design; a Latin
        hypercube fills the rest of its ``initial_samples``."""
        self.dim = dim
        self.seed = seed
        self.config = config or BOConfig()
        c = self.config
        self.gp = GaussianProcess(dim, c.length_scale, c.variance, c.noise, c.normalize)
        first = np.empty((0, dim)) if initial is None else np.atleast_2d(initial)
        from scipy.stats import qmc  # here: scipy.stats takes most of a second to import

        n_lhs = max(c.initial_samples - len(first), 0)
        sampler = qmc.LatinHypercube(d=dim, seed=np.random.default_rng([seed, 0x1A5]))
        lhs = sampler.random(n_lhs) if n_lhs else np.empty((0, dim))
        self._design = np.vstack([first, lhs])

    @classmethod
    def from_settings(cls, dim: int, seed: int, settings: Mapping[str, Any],
                      initial: np.ndarray | None = None,
                      record: dict[str, Any] | None = None) -> BayesianOptimizer:
        return cls(dim, seed, settings["bo"], initial=initial)

    @property
    def n(self) -> int:
        return self.gp.n

    def kappa(self, n: int | None = None) -> float:
        c = self.config
        if c.kappa != "limbo":
            return float(c.kappa)
        n = max(self.n if n is None else n, 1)
        return math.sqrt(2.0 * math.log(n ** (self.dim / 2 + 2) * math.pi**2 / (3 * c.delta)))

    def ask(self) -> np.ndarray:
        n0 = self.n
        picks: list[np.ndarray] = []
        try:
            for i in range(self.config.batch):
                k = n0 + i
                x = self._design[k] if k < len(self._design) else self._maximise(k)
                picks.append(x)
                if i + 1 < self.config.batch:  # kriging believer: pretend we saw the mean
                    self.gp.add(x, float(self.gp.predict(x[None, :])[0][0]))
        finally:
            self.gp.truncate(n0)
        return np.array(picks)

    def tell(self, x: np.ndarray, y: np.ndarray, sim_seconds: np.ndarray | None = None) -> None:
        for xi, yi in zip(np.atleast_2d(x), np.atleast_1d(y), strict=True):
            self.gp.add(xi, float(yi))

    def absorb(self, x: np.ndarray, y: np.ndarray) -> int:
        """Take stored trials directly: an ask depends only on the data, so it is exact."""
        self.tell(x, y)
        return len(x)

    def best(self) -> tuple[np.ndarray, float]:
        i = int(np.argmax(self.gp.y))
        return self.gp.x[i].copy(), float(self.gp.y[i])

    # -- the acquisition ------------------------------------------------------------

    def _maximise(self, k: int) -> np.ndarray:
        c = self.config
        rng = np.random.default_rng([self.seed, k])
        kappa = self.kappa(k)
        cands = self._candidates(rng)
        mu, sd = self.gp.predict(cands)
        ucb = mu + kappa * sd
        starts = cands[np.argsort(-ucb)[: c.refine]]
        x, v = self._ascend(starts, kappa, c.refine_iterations)
        return x[int(np.argmax(v))]

    def _ascend(self, x: np.ndarray, kappa: float, iterations: int) -> tuple[np.ndarray,
                                                                             np.ndarray]:
        """Projected gradient ascent of UCB from every row of ``x`` at once."""
        mu, sd, dmu, dsd = self.gp.predict_grad(x)
        value, grad = mu + kappa * sd, dmu + kappa * dsd
        step = np.full(len(x), 0.05)
        for _ in range(iterations):
            norm = np.linalg.norm(grad, axis=1, keepdims=True)
            trial = np.clip(x + step[:, None] * grad / np.maximum(norm, 1e-12), 0.0, 1.0)
            mu, sd, dmu, dsd = self.gp.predict_grad(trial)
            tv = mu + kappa * sd
            better = tv > value
            x = np.where(better[:, None], trial, x)
            value = np.where(better, tv, value)
            grad = np.where(better[:, None], dmu + kappa * dsd, grad)
            step = np.where(better, step * 1.5, step * 0.5)
            if (step < 1e-5).all():
                break
        return x, value

    def _candidates(self, rng: np.random.Generator) -> np.ndarray:
        c = self.config
        n_local = c.candidates // 2 if self.n else 0
        uniform = rng.random((c.candidates - n_local, self.dim))
        if not n_local:
            return uniform
        top = self.gp.x[np.argsort(-self.gp.y)[: min(5, self.n)]]
        centres = top[rng.integers(len(top), size=n_local)]
        radius = rng.choice([0.02, 0.05, 0.15], size=(n_local, 1))
        local = np.clip(centres + radius * rng.standard_normal((n_local, self.dim)), 0.0, 1.0)
        return np.vstack([uniform, local])
