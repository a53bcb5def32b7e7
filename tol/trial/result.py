"""What a trial returns, and how a diverging simulation is recognised."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from tol.trial.fitness import Fitness

FAILED_FITNESS = -1.0  # what a failed trial scores: below any trial that moved forward
MAX_HEIGHT = 1.0  # m; a core this high was thrown off the ground
MAX_SPEED = 5.0  # m/s between trajectory samples; no gait of these robots comes close


@dataclass
class TrialResult:
    """The core's trajectory and the fitness (None with a reason when the trial failed)."""

    times: np.ndarray  # (T,) s
    xy: np.ndarray  # (T, 2) m, world = starting frame of reference
    z: np.ndarray  # (T,) m
    heading: np.ndarray  # (T,) rad, direction the camera faces, from +x counter-clockwise
    fitness: Fitness | None
    sim_seconds: float
    wall_seconds: float
    failure: str | None = None

    @property
    def value(self) -> float:
        """The number a learner maximises: the fitness, or FAILED_FITNESS."""
        return self.fitness.fitness if self.fitness is not None else FAILED_FITNESS

    @property
    def failed(self) -> bool:
        return self.failure is not None


def divergence(times: np.ndarray, xy: np.ndarray, z: np.ndarray) -> str | None:
    """Why a trajectory cannot be trusted, or None when it looks physical."""
    bad = ~(np.isfinite(xy).all(axis=1) & np.isfinite(z))
    if bad.any():
        return f"simulation diverged (NaN at t = {times[np.argmax(bad)]:.2f} s)"
    high = z > MAX_HEIGHT
    if high.any():
        k = int(np.argmax(high))
        return f"body thrown off the ground (core at z = {z[k]:.2f} m, t = {times[k]:.2f} s)"
    if len(times) > 1:
        with np.errstate(all="ignore"):
            speed = np.linalg.norm(np.diff(xy, axis=0), axis=1) / np.diff(times)
        fast = speed > MAX_SPEED
        if fast.any():
            k = int(np.argmax(fast))
            return (f"simulation diverged (core moved at {speed[k]:.1f} m/s "
                    f"at t = {times[k + 1]:.2f} s)")
    return None


def heading_from_quat(q: np.ndarray) -> np.ndarray:
    """Yaw of the body's +y axis (the camera) for quaternions (w, x, y, z) in (..., 4)."""
    w, x, y, z = (q[..., i] for i in range(4))
    vx = 2 * (x * y - w * z)
    vy = 1 - 2 * (x * x + z * z)
    return np.arctan2(vy, vx)
