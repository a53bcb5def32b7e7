"""Runs that start from a stored run of another learner: a learner whose class says
``starts_as = "bo"`` (the BEA) asks in its first phase exactly what that learner alone asks
with the same seed and settings, so a comparison that holds that run already has the
first phase. The learner's ``prefix`` decides, on the stored run's trials and measured
costs, how many of them are its own (the BEA: its switch point,
:func:`tol.learn.learners.bea.switch_point`) and what it has recorded then; those trials are copied
into the new run with that record, and only the rest is simulated. Exact for the BEA's
fixed rule; for its timed gain rule it decides as the BEA would have with the stored
run's timings."""

from __future__ import annotations

import networkx as nx
from sqlalchemy import select

from tol.db.models import LearningRun, Status, TrialRecord
from tol.db.session import Database
from tol.learn.base import LEARNERS
from tol.learn.config import RunConfig
from tol.learn.registry import tables_of
from tol.learn.store import create_run, stored_config
from tol.trial.result import seen_fitness

COPIED = ("index", "phase", "params", "fitness", "displacement", "path_length", "parts",
          "world_seed", "sim_seconds", "wall_sim_seconds", "wall_learner_seconds",
          "failure")


def same_first_phase(first: str, a: RunConfig, b: RunConfig) -> bool:
    """Whether two runs' ``first`` phases ask the same trials (that learner's settings, the
    trials, the world and the seed; not the learner or what follows the phase)."""
    return (getattr(a.learning, first), a.learning.trial, a.world, a.seed) == \
        (getattr(b.learning, first), b.learning.trial, b.world, b.seed)


def from_prefix(db: Database, genome: nx.DiGraph, robot: str, cfg: RunConfig) -> int | None:
    """A new run of ``cfg`` made from a done run of the same robot whose learner is this
    one's first phase, with the trials of that phase copied; None if the learner has no
    such phase or there is no such run."""
    first = getattr(LEARNERS.get(cfg.learning.learner), "starts_as", None)
    if first is None:
        return None
    with db.session() as s:
        candidates = s.scalars(select(LearningRun).where(
            LearningRun.robot == robot, LearningRun.learner == first,
            LearningRun.status == Status.DONE, LearningRun.seed == cfg.seed)
            .order_by(LearningRun.id)).all()
    start = next((r for r in candidates
                  if same_first_phase(first, stored_config(r.config), cfg)), None)
    if start is None:
        return None
    with db.session() as s:
        trials = s.scalars(select(TrialRecord).where(TrialRecord.run_id == start.id)
                           .order_by(TrialRecord.index)).all()
        fitness = [seen_fitness(t.fitness) for t in trials]  # as that run saw them
        seconds = [t.wall_sim_seconds + t.wall_learner_seconds for t in trials]
        sims = [t.wall_sim_seconds for t in trials]
        at, record = LEARNERS.get(cfg.learning.learner).prefix(
            tables_of(cfg.learning.learner, cfg.learning.tables()), fitness, seconds, sims)
        keep = trials[: at if at is not None else cfg.learning.budget]
        rows = [{c: getattr(t, c) for c in COPIED} for t in keep]
    run_id = create_run(db, genome, cfg)
    with db.session() as s:
        s.add_all(TrialRecord(run_id=run_id, **r) for r in rows)
        run = s.get(LearningRun, run_id)
        run.evaluations = len(rows)
        run.record = record or None
        s.commit()
    return run_id
