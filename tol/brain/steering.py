"""Steering by the paper's scaling factor d_p(alpha).

alpha is the angle to the target, negative on the left and positive on the right,
within the camera's half field of view beta. When the target is on the left the left
joints are scaled by d_p(alpha), when it is on the right the right joints are; middle
joints never are. At alpha = 0 nothing changes, since d_p(0) = 1.
"""

from __future__ import annotations

import numpy as np

from tol.body.camera import BETA_DEG

P = 7.0


def steering_gain(alpha_deg: np.ndarray | float, beta_deg: float = BETA_DEG,
                  p: float = P) -> np.ndarray:
    """d_p(alpha) = ((beta - |alpha|) / beta)^p, with |alpha| clipped to beta."""
    a = np.minimum(np.abs(np.asarray(alpha_deg, dtype=float)), beta_deg)
    return ((beta_deg - a) / beta_deg) ** p


def steering_scale(alpha_deg: np.ndarray | float, sides: np.ndarray, beta_deg: float = BETA_DEG,
                   p: float = P) -> np.ndarray:
    """Per-joint factors ``sen`` for one or many angles: shape (..., n_joints).

    ``sides`` holds -1 (left), 0 (middle) or +1 (right) per joint, the signs alpha has
    on those sides: a joint is scaled when it is on the target's side.
    """
    alpha = np.asarray(alpha_deg, dtype=float)[..., None]
    d = steering_gain(alpha, beta_deg, p)
    scaled = (sides != 0) & (sides == np.sign(alpha))
    return np.where(scaled, d, 1.0)
