"""What a trial returns, and how a diverging simulation is recognised."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from tol.trial.fitness import path_length

FAILED_FITNESS = -1.0  # what a learner is told a failed trial scores: below any that moved


def seen_fitness(stored: float | None) -> float:
    """What a learner saw of a stored trial: its fitness, or FAILED_FITNESS for a failed
    one, which is stored without a fitness so that no average of trials counts it."""
    return FAILED_FITNESS if stored is None else stored
# A trial's summary (``tol simulate --json``) has these keys of tol's own and the task's
# parts besides, so a task's parts may not take these names (:mod:`tol.trial.task`).
SUMMARY_KEYS = ("genome", "fitness", "failed", "task", "displacement", "path_length",
                "final_position", "final_heading_deg", "sim_seconds", "wall_seconds",
                "weights", "stored_fitness")
MAX_HEIGHT = 1.0  # m; a core this high above the ground under it was thrown off
MAX_SPEED = 5.0  # m/s between trajectory samples; no gait of these robots comes close


@dataclass
class TrialResult:
    """The core's trajectory and the task's score (None with a reason when the trial
    failed): the fitness and the task's own parts, such as the directed task's delta."""

    times: np.ndarray  # (T,) s
    xy: np.ndarray  # (T, 2) m, world = starting frame of reference
    z: np.ndarray  # (T,) m
    heading: np.ndarray  # (T,) rad, direction the camera faces, from +x counter-clockwise
    score: dict[str, float] | None
    sim_seconds: float
    wall_seconds: float
    failure: str | None = None
    task_failed: bool = False  # the task itself broke (raised, or gave no finite number)
    world_seed: int | None = None  # the terrain's seed this trial ran on

    @property
    def value(self) -> float:
        """The number a learner maximises: the fitness, or FAILED_FITNESS."""
        return self.score["fitness"] if self.score is not None else FAILED_FITNESS

    @property
    def failed(self) -> bool:
        return self.failure is not None

    @property
    def displacement(self) -> float:
        """Straight-line distance in the ground plane from the first to the last position."""
        return float(np.hypot(*(self.xy[-1] - self.xy[0])))

    @property
    def path_length(self) -> float:
        return path_length(self.xy)

    @property
    def final_position(self) -> list[float]:
        return self.xy[-1].tolist()

    def parts(self) -> dict[str, float]:
        """The task's parts besides the fitness."""
        return {k: v for k, v in (self.score or {}).items() if k != "fitness"}

    def summary(self, genome: str, task: str, weights: np.ndarray,
                stored: float | None = None) -> dict[str, Any]:
        """The trial as one JSON-able dict: what it measured, the task's parts, the
        weights, and the fitness stored for them (a replay's), if any."""
        own = dict(zip(SUMMARY_KEYS, (
            genome, self.value, self.failure, task, self.displacement, self.path_length,
            self.final_position, math.degrees(self.heading[-1]), self.sim_seconds,
            self.wall_seconds, np.asarray(weights).tolist(), stored), strict=True))
        return {**own, **self.parts()}


def divergence(times: np.ndarray, xy: np.ndarray, z: np.ndarray,
               ground: np.ndarray | None = None) -> str | None:
    """Why a trajectory cannot be trusted, or None when it looks physical; ``ground`` is
    the surface's height under each sample (0: the flat floor)."""
    bad = ~(np.isfinite(xy).all(axis=1) & np.isfinite(z))
    if bad.any():
        return f"simulation diverged (NaN at t = {times[np.argmax(bad)]:.2f} s)"
    lift = z if ground is None else z - ground
    high = lift > MAX_HEIGHT
    if high.any():
        k = int(np.argmax(high))
        return (f"body thrown off the ground (core {lift[k]:.2f} m above it, "
                f"t = {times[k]:.2f} s)")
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
