"""Learning runs in the database: create, append trials as they finish, finish, load."""

from __future__ import annotations

import contextlib

import networkx as nx
import numpy as np
from sqlalchemy import select
from sqlalchemy.exc import SQLAlchemyError

from tol.body.layout import build_body
from tol.core.errors import InputError
from tol.core.progress import Progress
from tol.core.provenance import check_versions, machine_now, versions
from tol.core.settings import ConfigError, from_dict, to_dict
from tol.db.lease import leased
from tol.db.models import LearningRun, Status, TrialRecord, now
from tol.db.rows import stored_id
from tol.db.session import Database, open_database
from tol.genome.io import genome_facts, genome_from_dict, genome_hash
from tol.genome.kinds import load_kind
from tol.learn.base import Learner
from tol.learn.config import RunConfig, accepted_sources, check_sources, upgrade_stored
from tol.learn.loop import Outcome, TrialRow, check_buildable, learn, learner_record
from tol.trial.result import seen_fitness
from tol.trial.run import trial_estimate


def new_run(url: str | None, genome: nx.DiGraph, cfg: RunConfig) -> tuple[Database, int]:
    """A new learning run in the database at ``url`` (made if need be), once its learner,
    task and terrain load and its learner builds for this body: a run that cannot start
    leaves no database behind."""
    check_buildable(build_body(genome), cfg)
    db = open_database(url)
    return db, create_run(db, genome, cfg, checked=True)


def stored_run(url: str | None, run_id: int, genome: nx.DiGraph | None = None
               ) -> tuple[Database, nx.DiGraph, RunConfig]:
    """A stored run to continue, in the database at ``url`` (which must exist): the database,
    the run's genome and its settings. ``genome``, when given, must be the body it learned
    (by its modules, whatever its name)."""
    db = open_database(url, create=False, writes=True)
    run, stored, cfg, _ = load_run(db, run_id)
    if genome is not None and genome_hash(genome) != run.genome.hash:
        raise InputError(f"run {run_id} learned another genome")
    return db, stored, cfg


def open_run(url: str | None, genome: nx.DiGraph | None, cfg: RunConfig | None,
             resume: int | None = None) -> tuple[Database, int, nx.DiGraph, RunConfig]:
    """The learning run ``tol learn`` works on, and its database, genome and settings: with
    ``resume`` the stored run of that id (``genome``, if given, must be the body it learned;
    its stored settings are used), else a new run of ``genome`` with ``cfg``."""
    if resume is not None:
        db, stored, stored_cfg = stored_run(url, resume, genome)
        return db, resume, stored, stored_cfg
    if genome is None or cfg is None:
        raise InputError("a GENOME is needed (or --resume RUN_ID)")
    db, run_id = new_run(url, genome, cfg)
    return db, run_id, genome, cfg


def create_run(db: Database, genome: nx.DiGraph, cfg: RunConfig,
               individual_id: int | None = None, checked: bool = False) -> int:
    """Store a new run; its learner, task and terrain must load and its learner be
    buildable for this body first (one line if not; ``checked``: the caller did it)."""
    if not checked:
        check_buildable(build_body(genome), cfg)
    with db.session() as s:
        run = LearningRun(genome_id=db.genome_id(s, genome_facts(genome)),
                          individual_id=individual_id,
                          robot=str(genome.graph.get("name", "robot")),
                          learner=cfg.learning.learner, config=to_dict(cfg), seed=cfg.seed,
                          budget=cfg.learning.budget, sources=cfg.sources(),
                          versions=versions())
        s.add(run)
        s.commit()
        return run.id


def trial_fields(row: TrialRow) -> dict:
    """A trial's columns as plain values (picklable, for worker processes)."""
    r = row.result
    return dict(
        index=row.index, phase=row.phase, params=[float(v) for v in row.params],
        fitness=None if r is not None and r.failed else row.fitness,  # a failure has none
        displacement=r.displacement if r is not None else None,
        path_length=r.path_length if r is not None else None,
        parts=(r.parts() or None) if r is not None else None,
        world_seed=r.world_seed if r is not None else None,
        sim_seconds=r.sim_seconds if r is not None else 0.0,
        wall_sim_seconds=r.wall_seconds if r is not None else 0.0,
        wall_learner_seconds=row.wall_learner_seconds,
        failure=r.failure if r is not None else None)


def trial_record(run_id: int, row: TrialRow) -> TrialRecord:
    return TrialRecord(run_id=run_id, **trial_fields(row))


def run_sink(db: Database, run_id: int):
    """A sink for :func:`tol.learn.loop.learn` that commits every batch at once."""

    def sink(rows: list[TrialRow], opt: Learner | None) -> None:
        with db.session() as s:
            s.add_all(trial_record(run_id, row) for row in rows)
            run = s.get(LearningRun, run_id)
            run.evaluations = rows[-1].index + 1
            best = max(row.fitness for row in rows)
            if run.best_fitness is None or best > run.best_fitness:
                i = int(np.argmax([row.fitness for row in rows]))
                run.best_fitness = best
                run.best_weights = [float(v) for v in rows[i].params]
            run.record = learner_record(opt) or None
            s.commit()

    return sink


def finish_run(db: Database, run_id: int, outcome: Outcome | None, status: str,
               error: str | None = None) -> None:
    with db.session() as s:
        run = s.get(LearningRun, run_id)
        run.status = status
        run.finished_at = now()
        run.error = error
        if outcome is not None:
            apply_outcome(run, outcome)
        s.commit()


def apply_outcome(run: LearningRun, outcome: Outcome) -> None:
    """A finished learning run's result and costs into its row (every store uses this)."""
    run.evaluations = outcome.evaluations
    run.best_fitness = outcome.best_fitness
    run.best_weights = [float(v) for v in outcome.best_weights]
    run.record = outcome.record or None
    run.wall_seconds = outcome.wall_seconds
    run.learner_seconds = outcome.learner_seconds
    run.simulation_seconds = outcome.simulation_seconds


def load_run(db: Database, run_id: int) -> tuple[LearningRun, nx.DiGraph, RunConfig,
                                                 list[tuple[np.ndarray, float]]]:
    """A stored run, its genome, configuration and trials (in index order)."""
    if not stored_id(run_id):
        raise InputError(f"there is no learning run {run_id} in {db.url}")
    with db.session() as s:
        run = s.get(LearningRun, run_id)
        if run is None:
            raise InputError(f"there is no learning run {run_id} in {db.url}")
        graph = run.genome.graph
        trials = s.scalars(select(TrialRecord).where(TrialRecord.run_id == run_id)
                           .order_by(TrialRecord.index)).all()
        if [t.index for t in trials] != list(range(len(trials))):
            raise InputError(f"learning run {run_id} has gaps in its trials")
        history = [(np.array(t.params, dtype=float), seen_fitness(t.fitness)) for t in trials]
        s.expunge(run)
    try:
        cfg = stored_config(run.config)  # first: it registers the kinds of its [body]
        genome = genome_from_dict(graph)
    except InputError as e:
        raise InputError(f"learning run {run_id} in {db.url}: {e}") from None
    return run, genome, cfg, history


def stored_config(config: dict) -> RunConfig:
    """A stored run's configuration as today's tree reads it: settings added since take
    the values that do what the run did then (:func:`tol.learn.config.upgrade_stored`)."""
    try:
        return from_dict(RunConfig, upgrade_stored(config))
    except ConfigError as e:
        raise InputError(f"stored with a configuration this version of tol does not read "
                         f"({e})") from None


def spent_seconds(db: Database, run_id: int) -> tuple[float, float, float]:
    """What the stored trials cost: (wall, learner, simulation) seconds."""
    with db.session() as s:
        rows = s.execute(select(TrialRecord.wall_sim_seconds, TrialRecord.wall_learner_seconds)
                         .where(TrialRecord.run_id == run_id)).all()
    sim = float(sum(r[0] for r in rows))
    opt = float(sum(r[1] for r in rows))
    return sim + opt, opt, sim


def continue_run(db: Database, run_id: int, workers: int = 1,
                 progress: Progress | None = None, exact: bool = False) -> Outcome:
    """Run a stored learning run to its budget, from wherever its trials stop.

    A new run (no trials yet) starts from scratch; an interrupted one is replayed and
    goes on. The run's status says how it ended: done, interrupted or failed (with the
    error).
    """
    with leased(db, LearningRun, run_id, f"learning run {run_id} in {db.url}"):
        run, genome, cfg, history = load_run(db, run_id)
        with db.session() as s:  # where and beside what this stretch of it runs
            row = s.get(LearningRun, run_id)
            row.starts = [*(row.starts or []), machine_now()]
            s.commit()
        what = f"learning run {run_id} in {db.url}"
        if check_sources(run.sources, cfg.sources(), what):  # a change of code accepted
            with db.session() as s:
                s.get(LearningRun, run_id).sources = accepted_sources(run.sources,
                                                                      cfg.sources())
                s.commit()
        if history:  # a resume: say so if it runs under other versions than the run's
            check_versions(run.versions, what, exact)
        if progress is not None:
            if not history:  # a new run: what it will take, before the first trial
                progress.note("estimate: " + trial_estimate(
                    lambda: [build_body(genome)], cfg.learning.trial, cfg.world,
                    cfg.learning.budget, workers, f"{cfg.learning.trial.duration:g}-s trial"))
            progress.update(len(history))
        try:
            outcome = learn(build_body(genome), cfg, workers=workers, history=history,
                            record=run.record, sink=run_sink(db, run_id),
                            progress=progress, spent=spent_seconds(db, run_id))
        except BaseException as e:
            with contextlib.suppress(SQLAlchemyError):  # a full disk may refuse this too
                if isinstance(e, KeyboardInterrupt):
                    finish_run(db, run_id, None, Status.INTERRUPTED)
                else:
                    finish_run(db, run_id, None, Status.FAILED, error=f"{type(e).__name__}: {e}")
            raise
        finish_run(db, run_id, outcome, Status.DONE)
    return outcome


def run_to_budget(db: Database, run_id: int, workers: int = 1,
                  progress: Progress | None = None, exact: bool = False) -> tuple[dict, bool]:
    """Continue a stored run to its budget; (its summary, whether anything had to run)."""
    run, _, cfg, history = load_run(db, run_id)
    complete = run.status == Status.DONE and len(history) >= cfg.learning.budget
    if not complete:
        continue_run(db, run_id, workers, progress, exact)
    return run_summary(db, run_id), not complete


def run_summary(db: Database, run_id: int) -> dict:
    """A run's outcome and costs as stored (what ``tol learn --json`` prints)."""
    with db.session() as s:
        run = s.get(LearningRun, run_id)
        return {"run_id": run.id, "robot": run.robot, "learner": run.learner,
                "seed": run.seed, "budget": run.budget, "status": run.status,
                "best_fitness": run.best_fitness, "best_weights": run.best_weights,
                "evaluations": run.evaluations, "wall_seconds": run.wall_seconds,
                "learner_seconds": run.learner_seconds,
                "simulation_seconds": run.simulation_seconds, "record": run.record or {},
                "learner_share": run.learner_seconds / max(run.wall_seconds, 1e-12),
                "database": db.url}


def open_results(url: str, writes: bool = False) -> Database:
    """An existing database opened to read its results (``tol db``, ``tol report``, a
    notebook; ``writes``: and to store replays into it, refused now if it is read-only):
    every module kind of the user's that its runs name in their ``[body]`` is registered
    first, so its genomes read as the runs read them; one line if such a kind's code no
    longer loads."""
    db = open_database(url, create=False, writes=writes)
    with db.session() as s:
        configs = s.scalars(select(LearningRun.config)).all()
    names = {k for c in configs if isinstance(c, dict)
             for k in (c.get("body") or {}).get("kinds", ())}
    for name in sorted(names):
        load_kind(name)
    return db
