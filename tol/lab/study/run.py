"""Running a study: every arm for every seed, one evolution experiment each, resumable.

Each repetition is an experiment named ``<arm>-seed<seed>`` in the study's database: one
already done is skipped, one that was stopped resumes from its last generation (see
:func:`tol.evolution.loop.evolve`), so a study can be run in parts; one that fails is
logged and runs again on the next start, the others going on
(:mod:`tol.execution.grid`).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import replace

from sqlalchemy import select

from tol.core.writing import writable_output
from tol.db.models import Experiment, Status
from tol.db.session import Database, open_database
from tol.evolution.births import initial_newborns
from tol.evolution.experiment import ExperimentConfig, newborn_count
from tol.evolution.loop import evolve, first_estimate
from tol.evolution.store import check_code
from tol.execution.engines import make_executor
from tol.execution.grid import Job, run_grid
from tol.lab.analysis.queries import best
from tol.lab.analysis.terrain_swap import replay_on_worlds, stored_replays
from tol.lab.study.config import Arm, StudyConfig

RepKey = tuple[str, int]  # (arm, seed)


def run_study(cfg: StudyConfig, arms: list[Arm], log: Callable[[str], None] = print
              ) -> dict[RepKey, int]:
    """Run what is missing; returns the experiment id of every (arm, seed)."""
    writable_output(cfg.output, folder=True)  # the report's folder, before hours of work
    check_worlds(cfg, arms)
    executor = make_executor(cfg.execution)  # a refused engine leaves no database
    try:
        db = open_database(cfg.database)
        jobs, stored = [], 0
        for arm in arms:
            for seed in cfg.study.seeds:
                exp = arm.repetition(cfg, seed)
                status = _status(db, exp.name)
                if status == Status.DONE:
                    check_code(db, exp)
                    stored += 1
                else:
                    resume = status is not None
                    jobs.append(Job(exp.name, (exp, resume), resume))

        def work(task: tuple[ExperimentConfig, bool]) -> None:
            exp, resume = task
            evolve(exp, db, executor, resume=resume, log=lambda m: log("  " + m))

        if jobs:
            exps = [job.task[0] for job in jobs]
            trials = sum(newborn_count(e) * e.learning.budget for e in exps)
            log(first_estimate(exps[0], initial_newborns(exps[0])[0], trials,
                               executor.workers, bound="at most "))
        run_grid(jobs, work, log, "experiments", stored=stored, announce=True)
    finally:
        executor.close()
    reps = repetitions(db, cfg, arms)
    replay_champions(db, cfg, reps, log)
    return reps


def check_worlds(cfg: StudyConfig, arms: list[Arm]) -> None:
    """Every world the champions will be replayed on loads and builds, before the first
    repetition rather than after the last (one line if not)."""
    first = arms[0].repetition(cfg, cfg.study.seeds[0]).world if arms else None
    for terrain in cfg.study.worlds if first is not None else ():
        replace(first, terrain=terrain, resample="never", changes=(),
                options=first.options if terrain == first.terrain else {}).check_parts()


def replay_champions(db: Database, cfg: StudyConfig, reps: dict[RepKey, int],
                     log: Callable[[str], None]) -> None:
    """Each repetition's champion on every world of ``study.worlds`` (once; stored)."""
    worlds = list(cfg.study.worlds)
    for (arm, seed), exp in reps.items():
        done = stored_replays(db, exp)
        champion = best(db, 1, exp)[0]["key"]
        if worlds and set(worlds) - set(done.get(champion, {})):
            log(f"{arm}-seed{seed}: the champion {champion} on {', '.join(worlds)}")
            replay_on_worlds(db, worlds, 1, exp)


def _status(db: Database, name: str) -> str | None:
    with db.session() as s:
        return s.scalar(select(Experiment.status).where(Experiment.name == name)
                        .order_by(Experiment.id.desc()))


def repetitions(db: Database, cfg: StudyConfig, arms: list[Arm]) -> dict[RepKey, int]:
    """The finished repetitions, by (arm, seed)."""
    out = {}
    with db.session() as s:
        for arm in arms:
            for seed in cfg.study.seeds:
                found = s.scalar(select(Experiment.id).where(
                    Experiment.name == f"{arm.name}-seed{seed}", Experiment.status == Status.DONE)
                    .order_by(Experiment.id.desc()))
                if found is not None:
                    out[(arm.name, seed)] = found
    return out
