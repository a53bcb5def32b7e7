"""Trials: a body with a controller in a world for a while, scored by the fitness."""

from tol.trial.config import TrialConfig, WorldConfig
from tol.trial.evaluate import Evaluator

__all__ = ["Evaluator", "TrialConfig", "WorldConfig"]
