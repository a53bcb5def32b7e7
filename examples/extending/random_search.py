"""A learner of your own: random search in the unit cube, `batch` points per ask.

Used as ``learning.learner = "random_search:RandomSearch"`` (this file on the path: the
folder the command runs in). tol builds it as ``RandomSearch(dim, seed, **options)``
with ``[learning.options]`` as keyword arguments, and stores what ``record()`` returns
with the run.

    tol learn gecko7 --config random_search.toml
"""

import numpy as np


class RandomSearch:
    phase = "RS"  # the label each trial is stored with

    def __init__(self, dim: int, seed: int, batch: int = 5) -> None:
        self.rng = np.random.default_rng(seed)  # every random choice from the seed
        self.dim, self.batch = dim, batch
        self.best_x, self.best_y, self.told = np.full(dim, 0.5), -np.inf, 0

    def ask(self) -> np.ndarray:
        return self.rng.random((self.batch, self.dim))  # rows in [0, 1]^dim

    def tell(self, x: np.ndarray, y: np.ndarray, sim_seconds=None) -> None:
        self.told += len(y)
        i = int(np.argmax(y))
        if y[i] > self.best_y:
            self.best_x, self.best_y = np.array(x[i]), float(y[i])

    def best(self) -> tuple[np.ndarray, float]:
        return self.best_x, self.best_y

    def record(self) -> dict:
        return {"told": self.told}
