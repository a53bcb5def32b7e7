"""Infancy: learners that find CPG weights (BO, an evolution strategy and the BEA)."""

from tol.learn.base import Optimizer, replay
from tol.learn.bea import BEA, BEAConfig
from tol.learn.bo import BayesianOptimizer, BOConfig
from tol.learn.config import LearningConfig, RunConfig
from tol.learn.ea import EAConfig, EvolutionStrategy
from tol.learn.loop import Outcome, learn

__all__ = ["BEA", "BEAConfig", "BOConfig", "BayesianOptimizer", "EAConfig",
           "EvolutionStrategy", "LearningConfig", "Optimizer", "Outcome", "RunConfig", "learn",
           "replay"]
