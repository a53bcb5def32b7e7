"""An evolution strategy with self-adaptive step sizes under gain control.

Population 10, tournament selection of size 2, elitism 1, arithmetic crossover and,
with probability 0.8, uncorrelated Gaussian mutation with one self-adaptive step size
per dimension (sigma_i <- sigma_i exp(tau' N + tau N_i), tau' = 1/sqrt(2n),
tau = 1/sqrt(2 sqrt(n))), as in the authors' code. Each generation breeds 9 children
(the ask is one generation). Survivors are the best 10 of parents and children
(mu + lambda, ``survivors="plus"``, the default); the authors' code kept the best parent
and the 9 children (``"comma"``), which throws away, one generation after the switch,
the nine K-means seeds the BEA hands over (``benchmarks/es_phase.py`` shows the
population's spread collapsing and the ES then stalling; ``benchmarks/es_study.py``
measures both rules on the robots).

Gain control (the paper gives the idea, this is the project's formula). Every step
size is multiplied by a global factor g. After each generation the gain per evaluation
over the last ``window`` generations, G_recent = (f*_now - f*_then) / evaluations, is
compared with the gain per evaluation since the EA began, G_run:

- G_recent > G_run (progress faster than usual): g <- g * shrink (exploit: smaller steps);
- no improvement for ``patience`` generations (a stall): g <- g * grow (explore: larger
  steps), once per ``patience`` generations of stalling;
- otherwise g is unchanged; g stays in [g_min, g_max].

Growth is deliberately slow: on an elitist ES with 9 children a generation, a few
generations without a new best are normal, and growing on every one of them doubled the
final error on 18-D sphere and Rastrigin tests (``benchmarks/ea_gain_control.py``).
Evaluations are the unit of time: every trial costs the same simulated time and the EA's
own cost is negligible, so gain per evaluation is gain per second up to a constant, and
the run stays reproducible.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

import numpy as np

from tol.learn.base import EAConfig


class EvolutionStrategy:
    """The ES over the unit cube; ask/tell, one generation per ask."""

    name = "ea"
    colour = "tab:green"
    cost = 1
    uses: tuple[str, ...] = ()
    phase = name.upper()  # the label of its trials

    def __init__(self, dim: int, seed: int = 0, config: EAConfig | None = None,
                 initial: np.ndarray | None = None,
                 population: tuple[np.ndarray, np.ndarray] | None = None) -> None:
        """``initial`` = points (inherited weights) that open the random first population;
        ``population`` = (x, fitness) of an already evaluated one (the BEA's transfer)."""
        self.dim, self.seed = dim, seed
        self.config = config or EAConfig()
        c = self.config
        self.tau_global = 1.0 / math.sqrt(2.0 * dim)
        self.tau_local = 1.0 / math.sqrt(2.0 * math.sqrt(dim))
        self.generation = 0
        self.evaluations = 0
        self.g = 1.0
        self.best_history: list[float] = []  # best fitness after each generation
        self.eval_history: list[int] = []
        self.log: list[dict[str, float]] = []  # what each generation did (see _record)
        self._parent_f: np.ndarray | None = None  # the better parent's fitness per child
        self.pop_x = np.empty((0, dim))
        self.pop_sigma = np.empty((0, dim))
        self.pop_f = np.empty(0)
        self._pending_sigma: np.ndarray | None = None
        self._initial = np.empty((0, dim)) if initial is None else np.atleast_2d(initial)
        if population is not None:
            x, f = population
            self.pop_x = np.array(x, dtype=float)
            self.pop_f = np.array(f, dtype=float)
            self.pop_sigma = np.full_like(self.pop_x, c.sigma0)
            self._record()


    @classmethod
    def from_settings(cls, dim: int, seed: int, settings: Mapping[str, Any],
                      initial: np.ndarray | None = None,
                      record: dict[str, Any] | None = None) -> EvolutionStrategy:
        return cls(dim, seed, settings["ea"], initial=initial)

    def _rng(self) -> np.random.Generator:
        return np.random.default_rng([self.seed, 0xEA, self.generation])

    def ask(self) -> np.ndarray:
        c = self.config
        rng = self._rng()
        if len(self.pop_f) == 0:  # no population yet: a random one
            x = rng.random((c.population, self.dim))
            k = min(len(self._initial), c.population)
            x[:k] = self._initial[:k]
            self._pending_sigma = np.full_like(x, c.sigma0)
            return x
        n_children = c.population - min(c.elitism, len(self.pop_f))
        xs, sigmas, parent_f = [], [], []
        for _ in range(n_children):
            a, b = self._tournament(rng), self._tournament(rng)
            parent_f.append(max(self.pop_f[a], self.pop_f[b]))
            w = rng.random()
            x = w * self.pop_x[a] + (1 - w) * self.pop_x[b]
            sigma = 0.5 * (self.pop_sigma[a] + self.pop_sigma[b])
            if rng.random() < c.mutation_rate:
                sigma = sigma * np.exp(self.tau_global * rng.standard_normal()
                                       + self.tau_local * rng.standard_normal(self.dim))
                sigma = np.clip(sigma, c.sigma_min, c.sigma_max)
                x = reflect(x + self.g * sigma * rng.standard_normal(self.dim))
            xs.append(x)
            sigmas.append(sigma)
        self._pending_sigma = np.array(sigmas)
        self._parent_f = np.array(parent_f)
        return np.array(xs)

    def tell(self, x: np.ndarray, y: np.ndarray, sim_seconds: np.ndarray | None = None) -> None:
        c = self.config
        x, y = np.atleast_2d(x), np.atleast_1d(np.asarray(y, dtype=float))
        sigma = self._pending_sigma[: len(x)] if self._pending_sigma is not None else \
            np.full_like(x, c.sigma0)
        self._pending_sigma = None
        self.evaluations += len(x)
        parent_f, self._parent_f = self._parent_f, None
        improved = float(np.mean(y > parent_f[: len(y)])) if parent_f is not None else \
            float("nan")
        if len(self.pop_f) == 0:
            self.pop_x, self.pop_sigma, self.pop_f = x.copy(), sigma.copy(), y.copy()
        else:
            if c.survivors == "plus":  # mu + lambda: children must beat someone to stay
                all_x = np.vstack([self.pop_x, x])
                all_s = np.vstack([self.pop_sigma, sigma])
                all_f = np.concatenate([self.pop_f, y])
                keep = _best_distinct(all_x, all_f, c.population)
                self.pop_x, self.pop_sigma, self.pop_f = all_x[keep], all_s[keep], all_f[keep]
            else:  # the elite and the children
                keep = np.argsort(-self.pop_f, kind="stable")[: min(c.elitism, len(self.pop_f))]
                self.pop_x = np.vstack([self.pop_x[keep], x])
                self.pop_sigma = np.vstack([self.pop_sigma[keep], sigma])
                self.pop_f = np.concatenate([self.pop_f[keep], y])
        self.generation += 1
        self._record(improved)
        self._control_gain()

    def best(self) -> tuple[np.ndarray, float]:
        i = int(np.argmax(self.pop_f))
        return self.pop_x[i].copy(), float(self.pop_f[i])

    def _tournament(self, rng: np.random.Generator) -> int:
        entrants = rng.integers(len(self.pop_f), size=self.config.tournament)
        return int(entrants[np.argmax(self.pop_f[entrants])])

    def _record(self, improved: float = float("nan")) -> None:
        """The best so far, and the state of the search: step sizes (g times the median
        sigma), how spread the population is (mean distance to its centroid), and the
        share of children that beat the better of their parents."""
        best = float(self.pop_f.max())
        if self.best_history:
            best = max(best, self.best_history[-1])
        self.best_history.append(best)
        self.eval_history.append(self.evaluations)
        centre = self.pop_x.mean(axis=0)
        self.log.append({
            "generation": self.generation, "evaluations": self.evaluations, "best": best,
            "g": self.g, "step": self.g * float(np.median(self.pop_sigma)),
            "spread": float(np.linalg.norm(self.pop_x - centre, axis=1).mean()),
            "improved": improved})

    def _control_gain(self) -> None:
        c = self.config
        self.g = gain_step(self.g, self.best_history, self.eval_history, c)


def gain_step(g: float, best: list[float], evals: list[int], c: EAConfig) -> float:
    """One update of the step-size factor from the best-so-far history (see the module)."""
    if len(best) <= c.window:
        return g
    span = evals[-1] - evals[-1 - c.window]
    recent = (best[-1] - best[-1 - c.window]) / max(span, 1)
    overall = (best[-1] - best[0]) / max(evals[-1] - evals[0], 1)
    stalled = stall_length(best)
    if recent > overall:
        g *= c.shrink
    elif stalled and stalled % c.patience == 0:
        g *= c.grow
    return float(min(max(g, c.g_min), c.g_max))


def stall_length(best: list[float]) -> int:
    """Generations since the best fitness last improved."""
    k = 0
    while k + 1 < len(best) and best[-1 - k] <= best[-2 - k]:
        k += 1
    return k


def _best_distinct(x: np.ndarray, f: np.ndarray, k: int) -> np.ndarray:
    """Indices of the ``k`` best rows, copies of a kept row last: an unmutated child of
    two identical parents is their copy, and copies would fill a plus population until
    it stands on one point."""
    order = np.argsort(-f, kind="stable")
    first, copies, seen = [], [], set()
    for i in order:
        key = x[i].tobytes()
        (copies if key in seen else first).append(i)
        seen.add(key)
    return np.array((first + copies)[:k])


def reflect(x: np.ndarray) -> np.ndarray:
    """Fold values back into [0, 1] (mirror at the bounds)."""
    x = np.mod(x, 2.0)
    return np.where(x > 1.0, 2.0 - x, x)
