"""Brains: sensory-oscillator CPG networks derived from a body, and their steering."""

from tol.brain.cpg import CPG, CPGNetwork, weights_from_unit
from tol.brain.steering import BETA_DEG, steering_gain, steering_scale

__all__ = ["BETA_DEG", "CPG", "CPGNetwork", "steering_gain", "steering_scale",
           "weights_from_unit"]
