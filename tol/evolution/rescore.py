"""Survivors in a changed world: when ``[[world.changes]]`` changes the world at a
generation, every member of the population that learned (or was last scored) in the old
world is scored again in the new one before selection, by a replay of its learned
controller (no new learning), so that parents and newborns compete on the same ground.

The replay is the trial its learning run scored with (its trial settings, task and
target), in the new generation's world with the terrain seed that world gives a run of
the same seed, drawn once (never per trial). The score is stored with the generation's
population (``population.fitness``); the individual keeps its learned fitness.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np
from sqlalchemy import select

from tol.body import build_body
from tol.db.models import Individual, LearningRun
from tol.db.session import Database
from tol.evolution.experiment import ExperimentConfig
from tol.evolution.store import genome_of
from tol.learn.store import stored_config
from tol.trial.evaluate import Evaluator


def world_changed(exp: ExperimentConfig, generation: int) -> bool:
    """Whether the world of ``generation`` differs from the one before it."""
    return generation > 0 and exp.world.at(generation) != exp.world.at(generation - 1)


def rescore(db: Database, exp: ExperimentConfig, pop: list[Individual], generation: int
            ) -> dict[int, float]:
    """Each member's fitness in the world of ``generation``, by id (set on the detached
    members too, so that selection ranks them by it)."""
    with db.session() as s:
        runs = {r.individual_id: r.config for r in s.scalars(select(LearningRun).where(
            LearningRun.individual_id.in_([p.id for p in pop])))}
    out: dict[int, float] = {}
    for p in pop:
        run = stored_config(runs[p.id])
        world = replace(exp.world.at(generation).for_run(run.seed), resample="never")
        (result,) = Evaluator(build_body(genome_of(p)), run.learning.trial,
                              world=world).evaluate(np.array(p.weights, dtype=float))
        out[p.id] = p.fitness = result.value
    return out
