"""Brains: sensory-oscillator CPG networks derived from a body, and their steering.

The names below are imported on first use (numpy with them), so that a command's help
loads none of it.
"""

from __future__ import annotations

from tol.core.lazy import exports

_EXPORTS = {
    "CPG": "tol.brain.cpg", "CPGNetwork": "tol.brain.cpg", "weights_from_unit": "tol.brain.cpg",
    "BETA_DEG": "tol.brain.steering", "steering_gain": "tol.brain.steering",
    "steering_scale": "tol.brain.steering"}
__all__ = sorted(_EXPORTS)
__getattr__ = exports('tol.brain', _EXPORTS)
