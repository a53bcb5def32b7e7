"""The directed-locomotion fitness.

The paper writes F = E3 * (E1 / (delta + 1) - w * E2) with E1 = d cot(delta) and
E2 = d tan(delta), which are unbounded at delta = 0 and 90 degrees. Like the code
Revolve ran, this projects the end point onto the target line instead:

- E1 = d cos(delta): signed distance travelled along the target direction gamma
  (negative when the robot went backwards);
- E2 = d |sin(delta)|: distance of the end point from the target line;
- E3 = |E1| / (L + eps): how straight the way there was, L being the path length;
- delta in [0, pi] radians, w = 0.01.

L is summed over the trajectory as sampled (the trial's controller rate, 20 Hz by
default), not every 6 s as Revolve did, so wiggling counts against straightness.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass

import numpy as np

W_PENALTY = 0.01
EPS = 1e-10
STILL = 1e-9  # m; below this displacement the direction is undefined and delta = 0


@dataclass(frozen=True)
class Fitness:
    """The fitness and its parts."""

    fitness: float
    displacement: float  # d(p0, p1), m
    delta: float  # rad, deviation of p0 -> p1 from the target direction
    path_length: float  # L, m
    e1: float
    e2: float
    e3: float

    def to_dict(self) -> dict[str, float]:
        return asdict(self)


def path_length(xy: np.ndarray) -> float:
    """Length of a polyline of (x, y) samples."""
    xy = np.asarray(xy, dtype=float)
    if len(xy) < 2:
        return 0.0
    return float(np.sum(np.linalg.norm(np.diff(xy, axis=0), axis=1)))


def directed_locomotion(xy: np.ndarray, target_angle: float = 0.0,
                        w: float = W_PENALTY) -> Fitness:
    """Score a trajectory of (x, y) samples against the target direction ``target_angle``

    Coordinates are the robot's starting frame of reference (x East, y North, the
    robot facing North); gamma is in degrees clockwise from North, so 0 is straight
    ahead and 90 is due East (to the robot's right).
    """
    xy = np.asarray(xy, dtype=float)
    step = xy[-1] - xy[0]
    d = float(np.hypot(*step))
    length = path_length(xy)
    if d < STILL:
        return Fitness(0.0, d, 0.0, length, 0.0, 0.0, 0.0)
    gamma = math.radians(target_angle)
    direction = np.array([math.sin(gamma), math.cos(gamma)])
    cos_delta = float(np.clip(step @ direction / d, -1.0, 1.0))
    delta = math.acos(cos_delta)
    e1 = d * cos_delta
    e2 = d * math.sin(delta)
    e3 = abs(e1) / (length + EPS)
    return Fitness(e3 * (e1 / (delta + 1) - w * e2), d, delta, length, e1, e2, e3)
