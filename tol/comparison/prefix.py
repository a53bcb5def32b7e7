"""BEA runs that start from a stored BO run: the BEA's first phase asks exactly what BO
alone asks with the same seed and BO settings, so a comparison that holds that BO run
already has the BEA's BO phase. The switch is decided on the BO run's stored trials and
measured costs (:func:`tol.learn.bea.switch_point`), the trials up to it are copied into
the new BEA run with the switch point as its record, and only the ES phase is simulated.
Exact for the fixed rule; for the timed gain rule it decides as the BEA would have with
the BO run's timings."""

from __future__ import annotations

import networkx as nx
from sqlalchemy import select

from tol.db.models import LearningRun, Status, TrialRecord
from tol.db.session import Database
from tol.learn.bea import switch_point
from tol.learn.config import RunConfig
from tol.learn.store import create_run, stored_config
from tol.trial.result import seen_fitness

COPIED = ("index", "phase", "params", "fitness", "displacement", "path_length", "parts",
          "world_seed", "sim_seconds", "wall_sim_seconds", "wall_optimizer_seconds",
          "failure")


def same_bo_phase(a: RunConfig, b: RunConfig) -> bool:
    """Whether two runs' BO phases ask the same trials (BO's settings, the trials, the
    world and the seed; not the learner or what follows BO)."""
    return (a.learning.bo, a.learning.trial, a.world, a.seed) == \
        (b.learning.bo, b.learning.trial, b.world, b.seed)


def bea_from_bo(db: Database, genome: nx.DiGraph, robot: str, cfg: RunConfig) -> int | None:
    """A new BEA run of ``cfg`` made from a done BO run of the same robot whose BO phase is
    the same, with the trials up to the switch copied; None if there is no such BO run."""
    with db.session() as s:
        candidates = s.scalars(select(LearningRun).where(
            LearningRun.robot == robot, LearningRun.algorithm == "bo",
            LearningRun.status == Status.DONE, LearningRun.seed == cfg.seed)
            .order_by(LearningRun.id)).all()
    bo = next((r for r in candidates if same_bo_phase(stored_config(r.config), cfg)), None)
    if bo is None:
        return None
    with db.session() as s:
        trials = s.scalars(select(TrialRecord).where(TrialRecord.run_id == bo.id)
                           .order_by(TrialRecord.index)).all()
        fitness = [seen_fitness(t.fitness) for t in trials]  # as the BO run saw them
        seconds = [t.wall_sim_seconds + t.wall_optimizer_seconds for t in trials]
        sims = [t.wall_sim_seconds for t in trials]
        at = switch_point(cfg.learning.bea, cfg.learning.bo.initial_samples, fitness,
                          seconds, sims)
        keep = trials[: at if at is not None else cfg.learning.budget]
        rows = [{c: getattr(t, c) for c in COPIED} for t in keep]
    run_id = create_run(db, genome, cfg)
    with db.session() as s:
        s.add_all(TrialRecord(run_id=run_id, **r) for r in rows)
        run = s.get(LearningRun, run_id)
        run.evaluations = len(rows)
        run.record = {"switch_at": at} if at is not None else None
        s.commit()
    return run_id
