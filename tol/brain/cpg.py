"""The CPG network of sensory oscillators, derived from a body alone.

One oscillator per hinge with an x and a y neuron (w_yx = -w_xy) and an out neuron,
out = tanh(x); x neurons of neighbouring hinges are coupled. With z = (x, y) the network
is the paper's linear system dz/dt = A z, where

    dx_i/dt = -w_i y_i + sum_j c_ij x_j,    dy_i/dt = w_i x_i,

and each coupled pair (i, j) has one weight, c_ij = w_ij = -c_ji. That antisymmetry
makes A skew-symmetric: the exact flow exp(A t) is a rotation, so oscillations neither
die out nor explode. By default the state is advanced exactly, with the matrix
exponential over one controller period; ``update="literal"`` is the paper's discrete
update instead, z <- (I + A) z once per controller step, whose amplitude grows (by 12 %
per step at w = 0.5) until tanh turns the output into a square wave.

Parameter order: the n oscillator weights w_i in joint order (North to South, then
West to East; see :func:`tol.body.layout.joint_order`), then one weight per coupled
pair in the order of :func:`tol.body.frame.couplings`. Learners work in the unit cube
[0, 1]^d, mapped linearly onto ``weight_range`` (Revolve's [-1, 1]).

Time scale: a weight of 1 turns an uncoupled oscillator at ``hz_per_weight`` Hz (1 Hz by
default), so weights in [-1, 1] span gaits from standstill to 1 Hz alone and up to about
2 Hz with their neighbours' coupling.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, get_args

import numpy as np

from tol.body.frame import couplings
from tol.body.layout import Body
from tol.brain.registry import CPGUpdate

INITIAL_STATE = (-np.sqrt(0.5), np.sqrt(0.5))  # the paper's (x0, y0)
_LITERAL_LIMIT, _LITERAL_SHRINK = 1e100, 1e-90  # keep the literal update's growth finite


@dataclass(frozen=True)
class CPGNetwork:
    """The topology of a body's CPG: which joint drives what, and who is coupled."""

    joints: tuple[str, ...]  # module ids in oscillator order
    sides: np.ndarray  # -1 left, 0 middle, +1 right (see Joint.sign)
    pairs: np.ndarray  # (m, 2) coupled oscillator indices, i < j

    @classmethod
    def from_body(cls, body: Body) -> CPGNetwork:
        sides = np.array([j.sign for j in body.joints], dtype=int)
        pairs = np.array(couplings(body), dtype=int).reshape(-1, 2)
        return cls(tuple(j.module for j in body.joints), sides, pairs)

    @property
    def n_oscillators(self) -> int:
        return len(self.joints)

    @property
    def n_params(self) -> int:
        return self.n_oscillators + len(self.pairs)

    def system_matrix(self, weights: np.ndarray) -> np.ndarray:
        """A for one weight vector (shape (n_params,)), or a stack of them."""
        w = np.asarray(weights, dtype=float)
        n, m = self.n_oscillators, len(self.pairs)
        if w.shape[-1] != n + m:
            raise ValueError(f"expected {n + m} weights, got {w.shape[-1]}")
        a = np.zeros((*w.shape[:-1], 2 * n, 2 * n))
        idx = np.arange(n)
        a[..., idx, n + idx] = -w[..., :n]  # dx_i += w_yx y_i, w_yx = -w_xy
        a[..., n + idx, idx] = w[..., :n]  # dy_i += w_xy x_i
        if m:
            i, j = self.pairs[:, 0], self.pairs[:, 1]
            a[..., i, j] = w[..., n:]
            a[..., j, i] = -w[..., n:]
        return a


def weights_from_unit(u: np.ndarray, weight_range: tuple[float, float]) -> np.ndarray:
    """Map learner samples in [0, 1]^d linearly onto the weight range."""
    lo, hi = weight_range
    return lo + (hi - lo) * np.asarray(u, dtype=float)


@dataclass(frozen=True)
class CPG:
    """A running recipe: a network, its weights mapping, and how time advances."""

    network: CPGNetwork
    control_hz: float
    hz_per_weight: float
    update: CPGUpdate
    weight_range: tuple[float, float]

    @classmethod
    def from_trial(cls, network: CPGNetwork, trial: Any) -> CPG:
        """The recipe a trial's settings (a :class:`~tol.trial.config.TrialConfig`: its
        controller rate, time scale, update and weight range) give a network."""
        return cls(network, trial.control_hz, trial.hz_per_weight, trial.cpg_update,
                   trial.weight_range)

    def __post_init__(self) -> None:
        if self.update not in get_args(CPGUpdate):
            raise ValueError(f"unknown CPG update {self.update!r} (exact or literal)")

    def outputs(self, unit_params: np.ndarray, n_steps: int) -> np.ndarray:
        """out = tanh(x) at every controller step, for a batch: (batch, n_steps, n_joints).

        The oscillator state does not depend on the sensory input (sen only scales the
        output), so even closed-loop trials can compute it up front.
        """
        from scipy.linalg import expm

        u = np.atleast_2d(np.asarray(unit_params, dtype=float))
        a = self.network.system_matrix(weights_from_unit(u, self.weight_range))
        n = self.network.n_oscillators
        z0 = np.concatenate([np.full(n, INITIAL_STATE[0]), np.full(n, INITIAL_STATE[1])])
        if self.update == "exact":
            h = 2 * np.pi * self.hz_per_weight / self.control_hz
            step = np.stack([expm(ai * h) for ai in a])
            states = _powers_applied(step, z0, n_steps)
        else:
            states = _literal(np.eye(2 * n) + a, z0, n_steps)
        return np.tanh(states[..., :n])


def _powers_applied(step: np.ndarray, z0: np.ndarray, n_steps: int) -> np.ndarray:
    """States z_k = P^k z0 for k < n_steps, by doubling: log2(n_steps) matrix products."""
    batch, dim = step.shape[0], step.shape[1]
    states = np.broadcast_to(z0, (batch, 1, dim)).copy()
    power = step
    while states.shape[1] < n_steps:
        # z_{k + m} = P^m z_k for the m states we have.
        more = np.einsum("bij,bkj->bki", power, states)
        states = np.concatenate([states, more], axis=1)
        power = power @ power
    return states[:, :n_steps]


def _literal(step: np.ndarray, z0: np.ndarray, n_steps: int) -> np.ndarray:
    batch, dim = step.shape[0], step.shape[1]
    states = np.empty((batch, n_steps, dim))
    z = np.broadcast_to(z0, (batch, dim)).copy()
    for k in range(n_steps):
        states[:, k] = z
        z = np.einsum("bij,bj->bi", step, z)
        # The map is linear, so shrinking the state keeps its direction; at this size
        # every tanh is saturated at +-1 and still is after shrinking by 1e90.
        big = np.abs(z).max(axis=1, keepdims=True)
        z = np.where(big > _LITERAL_LIMIT, z * _LITERAL_SHRINK, z)
    return states
