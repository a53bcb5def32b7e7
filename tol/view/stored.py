"""What to watch, from a database: a stored learning run's best controller (a comparison's,
a study's, ``tol learn --db``'s) or an experiment's individual, with the settings of the
trial that scored it and the fitness stored for it; refused in one line if the user code
that made it has changed since."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from sqlalchemy import select

from tol.body import build_body
from tol.body.layout import Body
from tol.core.errors import InputError
from tol.db.models import LearningRun
from tol.db.rows import find_individual
from tol.db.session import Database
from tol.learn.config import RunConfig, check_sources, trial_sources
from tol.learn.replay_file import scoring_config
from tol.learn.store import load_run, open_results


@dataclass(frozen=True)
class Watched:
    """A controller ready to watch: its body, weights, the trial's settings, the fitness
    stored for that trial (None if nothing was stored) and what it is called."""

    body: Body
    params: np.ndarray
    run: RunConfig
    stored: float | None
    name: str


def from_run(db: Database, run_id: int) -> Watched:
    """A stored learning run's best controller, on the terrain of the trial that scored."""
    run, genome, cfg, _ = load_run(db, run_id)
    if run.best_weights is None or run.best_fitness is None:
        raise InputError(f"learning run {run_id} in {db.url} has no best controller to watch")
    cfg = scoring_config(db, run_id, cfg)
    check_sources(run.sources, trial_sources(cfg.learning.trial, cfg.world),
                  f"learning run {run_id} in {db.url}")
    return Watched(build_body(genome), np.array(run.best_weights, dtype=float), cfg,
                   float(run.best_fitness), f"{run.robot}-run{run_id}")


def from_individual(db: Database, ref: str, experiment: int | None = None) -> Watched:
    """An experiment's individual (by key, "g3-i7", or id): the best controller its
    learning found."""
    ind = find_individual(db, ref, experiment)
    with db.session() as s:
        run_id = s.scalar(select(LearningRun.id).where(LearningRun.individual_id == ind.id))
    if run_id is None:
        raise InputError(f"individual {ind.key} in {db.url} has no stored learning run to "
                         "watch")
    watched = from_run(db, run_id)
    return Watched(watched.body, watched.params, watched.run, watched.stored, ind.key)


def stored_watched(database: str, run: int | None = None, individual: str | None = None,
                   experiment: int | None = None) -> Watched:
    """What ``tol view DATABASE`` watches: learning run ``run``'s best controller, else
    ``individual`` of an experiment (the latest, unless ``experiment``)."""
    db = open_results(database)
    return from_run(db, run) if run is not None else from_individual(db, individual,
                                                                     experiment)
