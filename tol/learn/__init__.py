"""Infancy: learners that find CPG weights (BO, an evolution strategy, the BEA, CMA-ES and
any of the user's own), the learning loop and its storage.

The names below are imported on first use (the loop loads MuJoCo).
"""

from __future__ import annotations

from tol.lazy import exports

_EXPORTS = {
    "Optimizer": "tol.learn.base", "replay": "tol.learn.base", "BEA": "tol.learn.bea",
    "BEAConfig": "tol.learn.bea", "BayesianOptimizer": "tol.learn.bo",
    "BOConfig": "tol.learn.bo", "CMAES": "tol.learn.cmaes", "CMAESConfig": "tol.learn.cmaes",
    "LearningConfig": "tol.learn.config", "RunConfig": "tol.learn.config",
    "EAConfig": "tol.learn.ea", "EvolutionStrategy": "tol.learn.ea",
    "LEARNERS": "tol.learn.registry", "Outcome": "tol.learn.loop", "learn": "tol.learn.loop",
}
__all__ = sorted(_EXPORTS)
__getattr__ = exports("tol.learn", _EXPORTS)
