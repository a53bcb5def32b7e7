"""What one BO ask costs as observations accumulate (18 dimensions, like spider9).

For n observations: the incremental update of the GP (one observation), one full ask
(1000 candidates scored, 5 gradient-ascent refinements), and, for comparison, what
scikit-learn's GaussianProcessRegressor needs to refit and score the same candidates
(fixed kernel, no hyperparameter search) without any refinement.

    python benchmarks/bo_cost.py
"""

from __future__ import annotations

import statistics
import time

import numpy as np
from sklearn.gaussian_process import GaussianProcessRegressor
from sklearn.gaussian_process.kernels import Matern

from tol.learn.learners.bo import BayesianOptimizer

D = 18
rng = np.random.default_rng(0)
print(f"{'n':>5} {'add (ms)':>9} {'ask (ms)':>9} {'sklearn fit+predict (ms)':>25}")
for n in (50, 150, 300, 600, 1000, 1500):
    x = rng.random((n, D))
    y = -np.sum((x - 0.3) ** 2, axis=1)
    bo = BayesianOptimizer(D, 0)
    bo.tell(x[:-1], y[:-1])
    t = time.perf_counter()
    bo.tell(x[-1:], y[-1:])
    add = time.perf_counter() - t
    asks = []
    for _ in range(5):
        t = time.perf_counter()
        bo.ask()
        asks.append(time.perf_counter() - t)
    gpr = GaussianProcessRegressor(Matern(length_scale=0.2, nu=2.5, length_scale_bounds="fixed"),
                                   alpha=0.01, optimizer=None, normalize_y=True)
    cands = rng.random((1000, D))
    t = time.perf_counter()
    gpr.fit(x, y)
    gpr.predict(cands, return_std=True)
    sk = time.perf_counter() - t
    print(f"{n:>5} {1e3 * add:>9.2f} {1e3 * statistics.median(asks):>9.1f} {1e3 * sk:>25.1f}")
