"""The Triangle of Life, generation after generation.

Generation 0 is the seed genomes and random ones. Then, every generation: parents are
chosen (by tournament unless the experiment names another selection), their genomes
recombined and mutated into buildable children (morphogenesis), each child gets its
frame of reference and CPG and learns with the BEA (infancy, in parallel behind an
:class:`~tol.execution.base.Executor`), and survivors are selected (mature life). Every
random choice derives from the experiment seed and the individual's identity (its
generation and birth index), so the run is the same with any number of workers and in
any order of arrival; a killed run resumes from the database and ends with the same
population.
"""

from __future__ import annotations

import contextlib
import sys
import time
from collections import Counter
from collections.abc import Callable
from functools import partial

from sqlalchemy.exc import SQLAlchemyError

from tol.body.layout import build_body
from tol.core.errors import InputError
from tol.db.lease import kept
from tol.db.models import Experiment, Individual, Status
from tol.db.session import Database, open_database
from tol.evolution.archive import elites
from tol.evolution.asynchronous import evolve_asynchronously
from tol.evolution.births import Newborn, initial_newborns, job_of, offspring
from tol.evolution.experiment import ExperimentConfig, newborn_count, plan
from tol.evolution.infancy import InfancyJob, InfancyResult, learn_newborn
from tol.evolution.rescore import rescore, world_changed
from tol.evolution.results import Pace, describe, settle
from tol.evolution.selection import Member, pick_survivors
from tol.evolution.store import (
    best_trials,
    finish_experiment,
    population_of,
    record_generation,
    start_experiment,
    store_newborn,
    stored_individuals,
)
from tol.execution.base import Executor
from tol.execution.engines import make_executor
from tol.genome.io import genome_hash
from tol.trial.run import trial_estimate


def infancy(db: Database, exp_id: int, exp: ExperimentConfig, newborns: list[Newborn],
            executor: Executor, log: Callable[[str], None],
            learner: Callable[[InfancyJob], InfancyResult] = learn_newborn
            ) -> tuple[list[Individual], int]:
    """Learn every newborn not already stored; returns all of them as stored, and how many
    were learned now."""
    stored = stored_individuals(db, exp_id, [n.key for n in newborns])
    for n in newborns:
        if n.key in stored and stored[n.key].genome.hash != genome_hash(n.genome):
            raise InputError(f"stored individual {n.key} has another genome than this "
                             "experiment makes: the database belongs to another run")
    todo = [n for n in newborns if n.key not in stored]
    done = dict(stored)
    attempts = Counter()
    while todo:
        jobs = [job_of(exp, n) for n in todo]
        retry = []
        for i, result in executor.map_unordered(learner, jobs):
            n, cfg = todo[i], jobs[i].learn
            ind = settle(n, result, attempts, lambda n, r, failure, cfg=cfg: store_newborn(
                db, exp_id, n, r, cfg, failure=failure), log)
            if ind is None:
                retry.append(n)
            else:
                done[n.key] = ind
        todo = retry
    return [done[n.key] for n in newborns], len(newborns) - len(stored)


def survivors(exp: ExperimentConfig, pop: list[Individual], children: list[Individual]
              ) -> tuple[list[Individual], dict[int, int]]:
    """The next population, by the experiment's survivor selection, from the parents and
    the children that learned; under MAP-Elites the archive they make, with each elite's
    cell (by individual id; none otherwise)."""
    viable = [c for c in children if c.fitness is not None]
    by_id = {p.id: p for p in pop + viable}
    parents, kids = [Member.of(p) for p in pop], [Member.of(c) for c in viable]
    if exp.selection.mode == "map_elites":
        placed = elites(exp.selection.archive, parents, kids)
        return [by_id[m.id] for m, _ in placed], {m.id: cell for m, cell in placed}
    chosen = pick_survivors(exp.selection, parents, kids, exp.population.size)
    return [by_id[m.id] for m in chosen], {}


def evolve_generations(exp: ExperimentConfig, db: Database, exp_id: int, last: int,
                       executor: Executor, log: Callable[[str], None],
                       learner: Callable[[InfancyJob], InfancyResult], pace: Pace,
                       failures: Counter) -> None:
    """The generations after ``last``: each one's newborns learn, then survivors (the
    parents re-scored first where the world changed and the experiment asks for it)."""
    pop, rescored = population_of(db, exp_id, last)
    for gen in range(last + 1, exp.generations + 1):
        t = time.perf_counter()
        log(f"generation {gen}: {exp.population.offspring} newborns")
        born = offspring(exp, pop, gen, failures, partial(best_trials, db))
        children, learned = infancy(db, exp_id, exp, born,
                                    executor, log, learner)
        pace.add(len(children), learned)
        if exp.selection.world_change == "rescore" and world_changed(exp, gen):
            before = max(p.fitness for p in pop)
            rescored = rescore(db, exp, pop, gen)
            log(f"generation {gen}: the world changed; {len(pop)} parents re-scored in it "
                f"(best {before:.3f} -> {max(rescored.values()):.3f})")
        new, cells = survivors(exp, pop, children)
        alive = {p.id for p in new}
        died = [p.id for p in pop + children if p.id not in alive]
        record_generation(db, exp_id, gen, [p.id for p in new], died,
                          {i: f for i, f in rescored.items() if i in alive}, cells)
        pop = new
        log(f"{describe(gen, pop, time.perf_counter() - t)}; {pace.text()}")


def run_experiment(exp: ExperimentConfig, resume: bool = False,
                   log: Callable[[str], None] | None = None,
                   exact: bool = False) -> tuple[Database, int]:
    """Run (or resume, or extend) an experiment in its own database on the engine its
    ``[execution]`` names, which ends with it; returns the database and the experiment's
    id. The engine starts first, so one that cannot start leaves no database behind; a
    resume needs the database to exist."""
    exp.sources()  # every part of the user's loads (or is one line) before anything is made
    exp.world.check_parts()
    executor = make_executor(exp.execution)
    try:
        db = open_database(exp.database, create=not resume, writes=True)
        return db, evolve(exp, db, executor, resume=resume, log=log, exact=exact)
    finally:
        executor.close()


def evolve(exp: ExperimentConfig, db: Database, executor: Executor, resume: bool = False,
           log: Callable[[str], None] | None = None,
           learner: Callable[[InfancyJob], InfancyResult] = learn_newborn,
           exact: bool = False) -> int:
    """Run (or resume) an experiment; returns its id. A resume with more generations
    than the stored experiment extends it, exactly as if it had been planned so; with
    ``exact`` a resume under other package versions than the experiment's is refused.

    ``learner`` is what a worker runs for each newborn (a picklable function).
    """
    log = log or (lambda m: sys.stderr.write(m + "\n"))
    exp_id, last = start_experiment(db, exp, resume, exact)
    with kept(db, Experiment, exp_id):
        _evolve(exp, db, exp_id, last, executor, log, learner)
    return exp_id


def first_estimate(exp: ExperimentConfig, first: Newborn, trials: int, workers: int,
                   bound: str = "") -> str:
    """The estimate ``tol evolve`` (and ``tol study``, with ``bound`` "at most ") prints
    before it starts, from one trial of the first newborn's body timed here."""
    return f"estimate: {bound}" + trial_estimate(
        lambda: [build_body(first.genome)], exp.learning.trial, exp.world, trials, workers,
        f"{exp.learning.trial.duration:g}-s trial of {first.key}")


def _evolve(exp: ExperimentConfig, db: Database, exp_id: int, last: int, executor: Executor,
            log: Callable[[str], None], learner: Callable[[InfancyJob], InfancyResult]
            ) -> None:
    failures: Counter = Counter()
    pace = Pace(newborn_count(exp), exp.learning.budget)
    try:
        if last < 0:
            t = time.perf_counter()
            log(f"experiment {exp_id} ({exp.name}): {plan(exp)}")
            newborns = initial_newborns(exp)
            log(first_estimate(exp, newborns[0], pace.total * exp.learning.budget,
                               executor.workers))
            log(f"generation 0: {exp.population.size} newborns")
            pop, learned = infancy(db, exp_id, exp, newborns, executor, log, learner)
            pace.add(len(pop), learned)
            dead = [p.id for p in pop if p.fitness is None]
            first = next((p.failure for p in pop if p.fitness is None and p.failure), None)
            pop = [p for p in pop if p.fitness is not None]
            cells: dict[int, int] = {}
            if pop and exp.selection.mode == "map_elites":  # the archive they make
                kept, cells = survivors(exp, [], pop)
                dead += [p.id for p in pop if p.id not in cells]
                pop = kept
            if not pop:  # nothing to select from: the experiment cannot go on
                raise InputError(f"no newborn of generation 0 could learn (the first: "
                                 f"{first or 'no reason stored'}); experiment {exp_id} is "
                                 "stored as failed")
            record_generation(db, exp_id, 0, [p.id for p in pop], dead, cells=cells)
            log(f"{describe(0, pop, time.perf_counter() - t)}; {pace.text()}")
            last = 0
        else:
            pace.add(exp.population.size + last * exp.population.offspring, 0)
            log(f"experiment {exp_id} ({exp.name}): resuming after generation {last}")
        run = evolve_asynchronously if exp.selection.mode == "asynchronous" \
            else evolve_generations
        run(exp, db, exp_id, last, executor, log, learner, pace, failures)
        if failures:
            log("unbuildable children replaced: " + ", ".join(
                f"{k} {v}" for k, v in failures.most_common()))
    except BaseException as e:
        with contextlib.suppress(SQLAlchemyError):  # a full disk may refuse this too
            finish_experiment(db, exp_id, Status.INTERRUPTED if isinstance(e, KeyboardInterrupt)
                              else Status.FAILED, f"{type(e).__name__}: {e}")
        raise
    finish_experiment(db, exp_id, Status.DONE)
