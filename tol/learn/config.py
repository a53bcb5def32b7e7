"""The ``[learning]`` table and what a stored learning run is made of.

A learning run's outcome is decided by the learning settings, the world it learns in and
its seed, nothing else: :class:`RunConfig` holds exactly those, is stored with the run
(as plain data) and is all a worker needs besides the body.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal, get_args

from tol.config import MAX_SEED, Node, setting
from tol.learn.bea import BEAConfig
from tol.learn.bo import BOConfig
from tol.learn.ea import EAConfig
from tol.trial.config import TrialConfig, WorldConfig

Algorithm = Literal["bea", "bo", "ea"]
ALGORITHMS: tuple[str, ...] = get_args(Algorithm)
MAX_BUDGET = 100_000  # BO's exact GP would need tens of GB beyond this


@dataclass(frozen=True)
class LearningConfig(Node):
    """Infancy: how a body learns its controller."""

    algorithm: Algorithm = setting("bea", "the learner: 'bea' (BO, then the ES), 'bo' or 'ea'")
    budget: int = setting(1500, "evaluations (trials) per learning run", low=1, high=MAX_BUDGET)
    trial: TrialConfig = setting(TrialConfig, "each evaluation")
    bo: BOConfig = setting(BOConfig, "BO, alone and as the BEA's first phase")
    ea: EAConfig = setting(EAConfig, "the ES, alone and as the BEA's second phase")
    bea: BEAConfig = setting(BEAConfig, "the BEA's switch and transfer")


@dataclass(frozen=True)
class RunConfig(Node):
    """Everything that decides a learning run's outcome (stored with the run)."""

    learning: LearningConfig = setting(LearningConfig, "the learner and its trials")
    world: WorldConfig = setting(WorldConfig, "the task")
    seed: int = setting(0, "the run's random seed", low=0, high=MAX_SEED)

