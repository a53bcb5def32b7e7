"""CMA-ES (pycma, Hansen's reference implementation) over the unit cube.

It is what Revolve2's users learn CPG brains with, so it stands beside BO, the ES and the
BEA. The defaults are pycma's for the dimension: a population of 4 + 3 ln n and the
recombination weights; pycma has no default step size, and its documentation advises
about a quarter of the search domain's width, so ``sigma0`` is 0.25 of the cube. The
search starts from the cube's centre, or from inherited weights. Bounds are pycma's
own (``bounds = [0, 1]``: its boundary transformation keeps every point inside).

pycma draws from numpy's global random state; here every ask and tell runs on a state
of the learner's own, seeded from the run's seed, so runs are deterministic and resume
exactly whatever else the process draws. An ask repeated before its tell returns the
same batch (a run cut mid-generation asks again on resume), and the values of a
generation are told to pycma once the whole generation is known.
"""

from __future__ import annotations

import contextlib
from collections.abc import Iterator, Mapping
from typing import Any

import numpy as np

from tol.learn.base import CMAESConfig


class CMAES:
    """pycma's CMA-ES maximising over [0, 1]^dim; ask/tell."""

    name = "cmaes"
    colour = "tab:purple"
    cost = 1  # its own arithmetic is negligible next to a trial
    uses: tuple[str, ...] = ()

    def __init__(self, dim: int, seed: int = 0, config: CMAESConfig | None = None,
                 initial: np.ndarray | None = None) -> None:
        import cma  # here: pycma takes a moment to import

        self.dim, self.config = dim, config or CMAESConfig()
        x0 = np.full(dim, 0.5) if initial is None else np.atleast_2d(initial)[0]
        options: dict[str, Any] = {"bounds": [0.0, 1.0], "verbose": -9,
                                   # pycma's seed 0 means "from the clock": never pass it
                                   "seed": int(np.random.SeedSequence([seed, 0xC3A]).
                                               generate_state(1)[0]) | 1}
        if self.config.population:
            options["popsize"] = self.config.population
        self._state = np.random.RandomState(0).get_state()
        with self._own_random():
            self.es = cma.CMAEvolutionStrategy(x0, self.config.sigma0, options)
        self._raw: list[np.ndarray] = []  # pycma's own points: it is told exactly those
        self._asked: np.ndarray | None = None
        self._values: list[float] = []
        self._best_x, self._best_y = x0.copy(), -np.inf

    @classmethod
    def from_settings(cls, dim: int, seed: int, settings: Mapping[str, Any],
                      initial: np.ndarray | None = None,
                      record: dict[str, Any] | None = None) -> CMAES:
        return cls(dim, seed, settings["cmaes"], initial=initial)

    @property
    def phase(self) -> str:
        return "CMA"

    @contextlib.contextmanager
    def _own_random(self) -> Iterator[None]:
        outer = np.random.get_state()
        np.random.set_state(self._state)
        try:
            yield
        finally:
            self._state = np.random.get_state()
            np.random.set_state(outer)

    def ask(self) -> np.ndarray:
        """The rest of the current generation (all of it, unless some was told)."""
        if self._asked is None:
            with self._own_random():
                self._raw = self.es.ask()
            self._asked = np.clip(np.array(self._raw, dtype=float), 0.0, 1.0)
        return self._asked[len(self._values):].copy()

    def tell(self, x: np.ndarray, y: np.ndarray, sim_seconds: np.ndarray | None = None) -> None:
        x, y = np.atleast_2d(x), np.atleast_1d(np.asarray(y, dtype=float))
        for xi, yi in zip(x, y, strict=True):
            self._values.append(float(yi))
            if yi > self._best_y:
                self._best_x, self._best_y = xi.copy(), float(yi)
        if self._asked is not None and len(self._values) >= len(self._asked):
            with self._own_random():
                self.es.tell(self._raw, [-v for v in self._values])  # pycma minimises
            self._asked, self._values = None, []

    def best(self) -> tuple[np.ndarray, float]:
        return self._best_x.copy(), self._best_y

    def record(self) -> dict[str, Any]:
        """The step size and generations so far (stored with the run)."""
        return {"sigma": float(self.es.sigma), "generations": int(self.es.countiter),
                "population": int(self.es.popsize)}
