"""Brains: what turns a body's learned parameters into its servo targets, chosen by
``[learning.trial] brain``.

A brain is one object (a class with static methods, or any object) with

- ``n_params(body) -> int``: how many parameters it learns (the learner's dimension);
- ``outputs(body, params, trial, n_steps) -> array``: for a batch of parameter vectors in
  the unit cube, shape (batch, n_params), the servo target of every joint at every
  controller step, shape (batch, n_steps, n_joints), each in [-1, 1] (times the hinge's
  range: -1 and 1 are its stops). ``trial`` is the trial's settings (the
  :class:`~tol.trial.config.TrialConfig`: ``control_hz``, ``hz_per_weight``,
  ``weight_range``, ...); joints are ``body.joints`` in their order, each with its grid
  cell and side;
- optionally ``param_keys(body) -> list``: one hashable key per parameter saying what it
  belongs to (the CPG: ``("osc", cell)``, ``("pair", cell, cell)``), by which a child
  inherits its parents' parameters; a brain without it cannot be inherited.

Built in: ``"cpg"`` (:mod:`tol.brain.cpg`, the paper's sensory oscillators, the default)
and ``"sine"`` (one sine per hinge: amplitude, phase and offset). A brain of the user's
is ``"module:Name"``, recorded and checked like every part. The outputs are computed
before the trial runs, so every brain runs in the C rollout with no Python per step; in
the closed-loop scenarios the steering scales each side's outputs (the paper's ``sen``),
so every brain steers. What a brain returns is checked (shape, finite, in [-1, 1]) and a
brain that breaks the contract fails its trial in one line naming it.
"""

from __future__ import annotations

import math
from collections.abc import Hashable
from dataclasses import dataclass
from typing import Any

import numpy as np

from tol.body.frame import couplings
from tol.body.layout import Body
from tol.brain.cpg import CPG, CPGNetwork
from tol.brain.registry import BRAINS
from tol.core.errors import InputError
from tol.core.provenance import Source, builtin
from tol.core.registry import call_user

BOUND_SLACK = 1e-9  # outputs this far beyond [-1, 1] are rounding, clipped, not refused


class BrainError(InputError):
    """A brain that broke its contract (a wrong count, outputs of the wrong shape)."""


class CPGBrain:
    """The paper's CPG of sensory oscillators (:mod:`tol.brain.cpg`): one oscillator per
    hinge and one weight per coupled pair of neighbouring hinges."""

    @staticmethod
    def n_params(body: Body) -> int:
        return CPGNetwork.from_body(body).n_params

    @staticmethod
    def outputs(body: Body, params: np.ndarray, trial: Any, n_steps: int) -> np.ndarray:
        return CPG.from_trial(CPGNetwork.from_body(body), trial).outputs(params, n_steps)

    @staticmethod
    def param_keys(body: Body) -> list[Hashable]:
        cells = [j.grid for j in body.joints]
        return [("osc", c) for c in cells] + [("pair", *sorted((cells[i], cells[j])))
                                              for i, j in couplings(body)]


class SineBrain:
    """One sine per hinge at ``hz_per_weight`` Hz, uncoupled: its amplitude (0 to 1 of the
    hinge's range), phase (0 to 2 pi) and offset (-1 to 1), in that order per joint; the
    sum is clipped to the hinge's stops. A baseline and the contract's smallest example."""

    @staticmethod
    def n_params(body: Body) -> int:
        return 3 * len(body.joints)

    @staticmethod
    def outputs(body: Body, params: np.ndarray, trial: Any, n_steps: int) -> np.ndarray:
        u = np.atleast_2d(np.asarray(params, dtype=float)).reshape(-1, len(body.joints), 3)
        amplitude, phase, offset = u[..., 0], 2 * math.pi * u[..., 1], 2 * u[..., 2] - 1
        t = np.arange(n_steps) / trial.control_hz
        wave = np.sin(2 * math.pi * trial.hz_per_weight * t[None, :, None] + phase[:, None])
        return np.clip(offset[:, None] + amplitude[:, None] * wave, -1.0, 1.0)

    @staticmethod
    def param_keys(body: Body) -> list[Hashable]:
        return [(part, j.grid) for j in body.joints for part in ("amp", "phase", "offset")]


@dataclass(frozen=True)
class Brain:
    """A brain ready to drive bodies, behind the checks trials rely on, and its code."""

    name: str
    impl: Any
    source: Source

    def _call(self, what: str, *args: Any) -> Any:
        if self.source.module is None:  # tol's own: a bug keeps its traceback
            return getattr(self.impl, what)(*args)
        return call_user(f"brain {self.name}, in {what}(),", getattr(self.impl, what), *args,
                         error=BrainError)

    def n_params(self, body: Body) -> int:
        """How many parameters this brain learns for ``body`` (checked: an int from 0)."""
        n = self._call("n_params", body)
        if isinstance(n, bool) or not isinstance(n, int | np.integer) or n < 0:
            raise BrainError(f"brain {self.name}: n_params() returned {n!r}, not a count")
        return int(n)

    def outputs(self, body: Body, params: np.ndarray, trial: Any, n_steps: int) -> np.ndarray:
        """Servo targets in [-1, 1] per controller step: (batch, n_steps, n_joints)."""
        p = np.atleast_2d(np.asarray(params, dtype=float))
        out = np.asarray(self._call("outputs", body, p.copy(), trial, n_steps))
        want = (len(p), n_steps, len(body.joints))
        if out.shape != want or not np.isrealobj(out):
            raise BrainError(f"brain {self.name}: outputs() returned {out.dtype} of shape "
                             f"{out.shape}, not real numbers of shape {want}")
        out = out.astype(float)
        if not np.isfinite(out).all() or np.abs(out).max(initial=0.0) > 1 + BOUND_SLACK:
            raise BrainError(f"brain {self.name}: outputs() returned targets outside "
                             "[-1, 1] (or not finite)")
        return np.clip(out, -1.0, 1.0)

    def param_keys(self, body: Body) -> list[Hashable]:
        """What each parameter belongs to, for inheritance; one line if the brain has no
        keys or as many as it has parameters."""
        if not callable(getattr(self.impl, "param_keys", None)):
            raise BrainError(f"brain {self.name} cannot be inherited: it has no "
                             "param_keys(body)")
        keys = list(self._call("param_keys", body))
        if len(keys) != self.n_params(body) or len(set(keys)) != len(keys):
            raise BrainError(f"brain {self.name}: param_keys() gave {len(keys)} keys "
                             f"({len(set(keys))} distinct) for {self.n_params(body)} "
                             "parameters")
        return keys


def resolve_brain(name: str) -> Brain:
    """The brain a name means; one line if it is unknown or its code does not load."""
    if (known := BRAINS.get(name)) is not None:
        return Brain(name, known, builtin(name))
    impl, source = BRAINS.resolve(name)
    return Brain(name, impl, source)
