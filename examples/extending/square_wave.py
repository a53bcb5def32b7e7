"""A brain of one's own: a square wave per hinge, its phase the one parameter.

Used as ``[learning.trial] brain = "square_wave:SquareWave"`` (see square_wave.toml).
"""

import numpy as np


class SquareWave:
    """Each hinge swings from stop to stop at ``hz_per_weight`` Hz; the learner chooses
    when in the period each one turns (a phase in [0, 1) of the period)."""

    @staticmethod
    def n_params(body):
        return len(body.joints)

    @staticmethod
    def outputs(body, params, trial, n_steps):
        """(batch, n_steps, n_joints) servo targets in [-1, 1], before the trial runs."""
        t = np.arange(n_steps) / trial.control_hz * trial.hz_per_weight
        return np.where(np.sin(2 * np.pi * (t[None, :, None] + params[:, None, :])) >= 0,
                        1.0, -1.0)

    @staticmethod
    def param_keys(body):
        """Each phase belongs to its hinge's place: children inherit it there."""
        return [("phase", joint.grid) for joint in body.joints]
