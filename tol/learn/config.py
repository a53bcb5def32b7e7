"""The ``[learning]`` table and what a stored learning run is made of.

A learning run's outcome is decided by the learning settings, the world it learns in and
its seed, nothing else: :class:`RunConfig` holds exactly those, is stored with the run
(as plain data) and is all a worker needs besides the body.
"""

from __future__ import annotations

import copy
from dataclasses import dataclass
from typing import Any, Literal, get_args

from tol.config import MAX_SEED, Node, fill_absent, setting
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



# Settings added since runs were first stored -> the value that does what runs did then.
IMPLIED = {"learning.ea.survivors": "comma"}


def upgrade_stored(stored: dict[str, Any]) -> dict[str, Any]:
    """A run's stored configuration as today's tree reads it, so that runs stored by an
    older tol resume: the flat layout from before the configuration tree is rewritten
    (``trial.gamma_deg`` became ``world.target_angle``, ``bea.bo``/``bea.ea`` moved up,
    ``bo.n_init`` became ``initial_samples``, a ``kappa`` of null became ``"limbo"``), and
    a setting added since gets the value that does what the run did then, not today's
    default (``ea.survivors``: the ES was ``"comma"`` before the setting existed)."""
    d = copy.deepcopy(stored)
    if "learning" not in d:
        trial = dict(d.get("trial", {}))
        angle = trial.pop("gamma_deg", 0.0)
        bea = dict(d.get("bea", {}))
        bo, ea = dict(bea.pop("bo", {})), dict(bea.pop("ea", {}))
        if "n_init" in bo:
            bo["initial_samples"] = bo.pop("n_init")
        if "kappa" in bo and bo["kappa"] is None:
            bo["kappa"] = "limbo"
        d = {"learning": {"algorithm": d.get("algorithm", "bea"), "budget": d.get("budget"),
                          "trial": trial, "bo": bo, "ea": ea, "bea": bea},
             "world": {"target_angle": angle}, "seed": d.get("seed", 0)}
    return fill_absent(d, IMPLIED)
