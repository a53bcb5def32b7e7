"""A Gaussian process with fixed hyperparameters, grown one observation at a time.

The paper's BO (Limbo's defaults) never re-optimises hyperparameters, so the kernel
matrix only ever gains rows. This GP keeps the inverse of its Cholesky factor and
extends it by one row per observation (O(n^2) matrix-vector work) instead of
refactorising (O(n^3)); predicting many candidates is then two matrix products, and
the gradients of the mean and standard deviation are analytic and batched, for the
acquisition maximiser's local refinement.

Hand-written rather than scikit-learn's GaussianProcessRegressor, which refactorises on
every fit and gives no gradient with respect to the input (see the README's BO figures).
"""

from __future__ import annotations

import numpy as np

SQRT5 = np.sqrt(5.0)


def scaled_distance(a: np.ndarray, b: np.ndarray, length: float) -> np.ndarray:
    """Distances between the rows of ``a`` and ``b`` in length scales (one matrix product)."""
    sq = np.sum(a * a, axis=1)[:, None] + np.sum(b * b, axis=1)[None, :] - 2.0 * a @ b.T
    return np.sqrt(np.maximum(sq, 0.0)) / length


def matern52(a: np.ndarray, b: np.ndarray, length: float, variance: float) -> np.ndarray:
    """Matern 5/2 covariance between the rows of ``a`` and ``b``."""
    r = scaled_distance(a, b, length)
    return variance * (1.0 + SQRT5 * r + 5.0 / 3.0 * r * r) * np.exp(-SQRT5 * r)


class GaussianProcess:
    """GP regression with a Matern 5/2 kernel and a constant mean (the data's mean).

    With ``normalize`` the observations are standardised (divided by their standard
    deviation) before the fixed kernel variance applies, so that the signal variance
    of 1 means one standard deviation of the data whatever the fitness's units.
    """

    def __init__(self, dim: int, length: float = 0.2, variance: float = 1.0,
                 noise: float = 0.01, normalize: bool = True, capacity: int = 256) -> None:
        self.dim, self.length, self.variance, self.noise = dim, length, variance, noise
        self.normalize = normalize
        self._x = np.empty((capacity, dim))
        self._y = np.empty(capacity)
        self._linv = np.zeros((capacity, capacity))  # inverse of the Cholesky factor
        self.n = 0
        self._alpha: np.ndarray | None = None

    @property
    def x(self) -> np.ndarray:
        return self._x[: self.n]

    @property
    def y(self) -> np.ndarray:
        return self._y[: self.n]

    @property
    def mean(self) -> float:
        return float(self._y[: self.n].mean()) if self.n else 0.0

    @property
    def scale(self) -> float:
        """Units of the data per unit of the GP (its standard deviation, or 1)."""
        if not self.normalize or self.n < 2:
            return 1.0
        sd = float(self._y[: self.n].std())
        return sd if sd > 1e-12 else 1.0

    def add(self, x: np.ndarray, y: float) -> None:
        """Condition on one more observation: one new row of L^-1."""
        x = np.asarray(x, dtype=float).reshape(self.dim)
        if self.n == len(self._y):
            self._grow()
        n = self.n
        diag = self.variance + self.noise
        if n:
            k = matern52(self._x[:n], x[None, :], self.length, self.variance)[:, 0]
            linv = self._linv[:n, :n]
            row = linv @ k  # the new row of L is (row, d)
            d = np.sqrt(max(diag - row @ row, 1e-12))
            self._linv[n, :n] = -(row @ linv) / d
            self._linv[n, n] = 1.0 / d
        else:
            self._linv[0, 0] = 1.0 / np.sqrt(diag)
        self._x[n], self._y[n] = x, y
        self.n = n + 1
        self._alpha = None  # the mean and the scale changed with y

    def truncate(self, n: int) -> None:
        """Forget every observation after the first ``n`` (drops fantasies)."""
        self.n = min(self.n, n)
        self._alpha = None

    def _grow(self) -> None:
        cap = 2 * len(self._y)
        x, y, linv = np.empty((cap, self.dim)), np.empty(cap), np.zeros((cap, cap))
        x[: self.n], y[: self.n] = self._x[: self.n], self._y[: self.n]
        linv[: self.n, : self.n] = self._linv[: self.n, : self.n]
        self._x, self._y, self._linv = x, y, linv

    def _weights(self) -> np.ndarray:
        """alpha = K^-1 (y - mean) / scale."""
        if self._alpha is None:
            linv = self._linv[: self.n, : self.n]
            self._alpha = linv.T @ (linv @ ((self.y - self.mean) / self.scale))
        return self._alpha

    def predict(self, xs: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Posterior mean and standard deviation at the rows of ``xs``."""
        xs = np.atleast_2d(xs)
        if self.n == 0:
            return np.full(len(xs), 0.0), np.full(len(xs), np.sqrt(self.variance))
        k = matern52(xs, self.x, self.length, self.variance)
        mu = self.mean + self.scale * (k @ self._weights())
        v = k @ self._linv[: self.n, : self.n].T  # rows: L^-1 k
        var = np.maximum(self.variance - np.sum(v * v, axis=1), 1e-12)
        return mu, self.scale * np.sqrt(var)

    def predict_grad(self, xs: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray,
                                                     np.ndarray]:
        """Mean, std and their gradients at the rows of ``xs``: (m,), (m,), (m, d), (m, d)."""
        xs = np.atleast_2d(xs)
        m = len(xs)
        if self.n == 0:
            zero = np.zeros((m, self.dim))
            return np.zeros(m), np.full(m, np.sqrt(self.variance)), zero, zero
        x = self.x
        r = scaled_distance(xs, x, self.length)
        e = np.exp(-SQRT5 * r)
        k = self.variance * (1.0 + SQRT5 * r + 5.0 / 3.0 * r * r) * e
        # dk/dx = coef * (x - x_i), coef = -variance * 5 / (3 l^2) * (1 + sqrt5 r) exp(-sqrt5 r);
        # sum_i w_i coef_i (x - x_i) = x sum_i w_i coef_i - (w coef) @ X: no (m, n, d) tensor.
        coef = -self.variance * 5.0 / (3.0 * self.length**2) * (1.0 + SQRT5 * r) * e

        def weighted(w: np.ndarray) -> np.ndarray:
            wc = coef * w
            return xs * wc.sum(axis=1)[:, None] - wc @ x

        c = self.scale
        alpha = self._weights()
        mu = self.mean + c * (k @ alpha)
        dmu = c * weighted(alpha[None, :])
        linv = self._linv[: self.n, : self.n]
        v = k @ linv.T
        var = np.maximum(self.variance - np.sum(v * v, axis=1), 1e-12)
        sd = np.sqrt(var)
        dsd = -weighted(v @ linv) / sd[:, None]  # v @ linv = K^-1 k per row
        return mu, c * sd, dmu, c * dsd
