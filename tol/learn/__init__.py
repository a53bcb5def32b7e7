"""Infancy: learners that find CPG weights (BO, an evolution strategy, the BEA, CMA-ES and
any of the user's own), the learning loop and its storage.

The names below are imported on first use (the loop loads MuJoCo).
"""

from __future__ import annotations

from tol.core.lazy import exports

_EXPORTS = {
    "Learner": "tol.learn.base", "replay": "tol.learn.base",
    "BEA": "tol.learn.learners.bea", "BEAConfig": "tol.learn.base",
    "BayesianOptimizer": "tol.learn.learners.bo", "BOConfig": "tol.learn.base",
    "CMAES": "tol.learn.learners.cmaes", "CMAESConfig": "tol.learn.base",
    "EAConfig": "tol.learn.base", "EvolutionStrategy": "tol.learn.learners.ea",
    "LearningConfig": "tol.learn.config", "RunConfig": "tol.learn.config",
    "LEARNERS": "tol.learn.base", "Outcome": "tol.learn.loop", "learn": "tol.learn.loop",
}
__all__ = sorted(_EXPORTS)
__getattr__ = exports("tol.learn", _EXPORTS)
