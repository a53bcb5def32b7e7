"""Running a comparison: one learning run per (robot, learner, seed), resumable.

A BEA run whose BO phase a stored BO run already made starts from that run's trials
(:mod:`tol.lab.comparison.prefix`), so only its ES phase is simulated.

Every run is stored; runs already done with the same configuration are reused and
unfinished ones continue from their trials, so an interrupted comparison goes on where it
stopped. The runs are jobs on the same :class:`~tol.execution.base.Executor` as
evolution's newborns; each writes its own trials (SQLite in WAL mode takes one writer at
a time and makes the others wait).
"""

from __future__ import annotations

from collections.abc import Callable

from sqlalchemy import select
from threadpoolctl import threadpool_limits

from tol.body.layout import build_body
from tol.core.errors import InputError
from tol.db.models import LearningRun, Status
from tol.db.session import Database, absolute_url, open_database
from tol.execution.base import JOB_THREADS, Executor
from tol.execution.engines import make_executor
from tol.execution.grid import Job, run_grid
from tol.genome.io import genome_hash, load_genome
from tol.lab.comparison.config import ComparisonConfig
from tol.lab.comparison.prefix import from_prefix
from tol.learn.config import RunConfig, accepted_sources, check_sources
from tol.learn.registry import cost
from tol.learn.store import continue_run, create_run, stored_config
from tol.trial.run import trial_estimate

RunKey = tuple[str, str, int]  # (robot, learner, seed)


def run_job(job: tuple[str, int]) -> int:
    """One learning run in a worker; BLAS on one thread, as in infancy, so that runs side
    by side do not slow each other down and the GP's arithmetic is the same everywhere."""
    db_url, run_id = job
    with threadpool_limits(limits=JOB_THREADS):
        continue_run(open_database(db_url), run_id, workers=1)
    return run_id


def _estimate(cmp: ComparisonConfig, runs: int, workers: int) -> str:
    """The comparison's first estimate: at most its runs' whole budgets (a resumed run has
    fewer trials left), at the mean time one trial of each robot takes here."""
    c, trial = cmp.compare, cmp.learning.trial
    return "at most " + trial_estimate(
        lambda: [build_body(load_genome(r)) for r in c.robots], trial, cmp.world,
        runs * cmp.learning.budget, workers,
        f"{trial.duration:g}-s trial, the mean over {', '.join(c.robots)},")


def run_comparison(cmp: ComparisonConfig, log: Callable[[str], None] = print
                   ) -> dict[RunKey, int]:
    """Run what is missing; returns the run id of every (robot, learner, seed). The
    engine is made first, so an engine that cannot start leaves no database behind."""
    executor = make_executor(cmp.execution)
    dispatched: list[int] = []
    try:
        return _run(cmp, executor, log, dispatched)
    except KeyboardInterrupt:  # the workers end first, then their runs say they stopped
        executor.close()
        mark_interrupted(open_database(cmp.compare.db), dispatched)
        raise
    finally:
        executor.close()


def mark_interrupted(db: Database, run_ids: list[int]) -> None:
    """Runs a stopped comparison left running (their workers ended with it) as
    interrupted, so the record says so; the next start continues them from their trials."""
    with db.session() as s:
        for run in s.scalars(select(LearningRun).where(LearningRun.id.in_(run_ids),
                                                       LearningRun.status == Status.RUNNING)):
            run.status = Status.INTERRUPTED
        s.commit()


def _run(cmp: ComparisonConfig, executor: Executor, log: Callable[[str], None],
         dispatched: list[int]) -> dict[RunKey, int]:
    db = open_database(cmp.compare.db)
    done = completed_runs(db, cmp)
    check_code(db, done, cmp)
    unfinished = completed_runs(db, cmp, status=(Status.RUNNING, Status.INTERRUPTED,
                                                           Status.FAILED))
    jobs = []
    c = cmp.compare
    for learner in sorted(c.learners, key=cost, reverse=True):  # the longest runs first
        for robot in c.robots:
            genome = load_genome(robot)
            for seed in c.seeds:
                key = (genome.graph.get("name", robot), learner, seed)
                if key in done:
                    continue
                run_id = unfinished.get(key)  # killed before: go on from its stored trials
                if run_id is None:  # created here, so only the main process adds runs
                    cfg = cmp.run_config(learner, seed)
                    run_id = from_prefix(db, genome, key[0], cfg) or \
                        create_run(db, genome, cfg)
                jobs.append(Job(f"run {run_id}: {robot} {learner} seed {seed}",
                                (absolute_url(db.url), run_id), key in unfinished))
    dispatched += [job.task[1] for job in jobs]
    if jobs:
        log("estimate: " + _estimate(cmp, len(jobs), executor.workers))
    run_grid(jobs, run_job, log, "runs", stored=len(done), executor=executor)
    return completed_runs(db, cmp)


def completed_runs(db: Database, cmp: ComparisonConfig, status: tuple[str, ...] = (Status.DONE,)
                   ) -> dict[RunKey, int]:
    """The comparison's stored runs with one of these statuses, by (robot, learner, seed)."""
    c = cmp.compare
    bodies = {str(g.graph.get("name", r)): genome_hash(g)
              for r in c.robots for g in [load_genome(r)]}
    out: dict[RunKey, int] = {}
    with db.session() as s:
        rows = s.scalars(select(LearningRun).where(LearningRun.status.in_(status))
                         .order_by(LearningRun.id))
        for run in rows:
            if run.robot not in bodies or run.learner not in c.learners \
                    or run.seed not in c.seeds:
                continue
            if run.genome.hash != bodies[run.robot]:  # the same name, another body since
                continue
            if _stored_config(run) == cmp.run_config(run.learner, run.seed):
                out.setdefault((run.robot, run.learner, run.seed), run.id)
    return out


def check_code(db: Database, runs: dict[RunKey, int], cmp: ComparisonConfig) -> None:
    """Stored runs are reused only if the code that made them is the code now: a learner,
    task or terrain of the user's edited since is refused in one line, never mixed in."""
    with db.session() as s:
        for (_, learner, seed), run_id in runs.items():
            run, now = s.get(LearningRun, run_id), cmp.run_config(learner, seed).sources()
            if check_sources(run.sources, now, f"stored learning run {run_id} in {db.url}"):
                run.sources = accepted_sources(run.sources, now)  # accepted: both recorded
        s.commit()


def _stored_config(run: LearningRun) -> RunConfig | None:
    """A stored run's configuration as today's tree reads it (settings added since take
    the values that do what was done then), or None if it no longer reads."""
    try:
        return stored_config(run.config)
    except InputError:
        return None
