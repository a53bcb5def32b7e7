"""The lineage database side of evolution: experiments, individuals, populations.

Only the main process writes. An individual, its learning run and all its trials go in
one transaction, so a killed run has either all of a newborn or none of it.
"""

from __future__ import annotations

import networkx as nx
import numpy as np
from sqlalchemy import select

from tol.core.errors import InputError
from tol.core.provenance import check_versions, versions
from tol.core.settings import differences, from_dict
from tol.db.lease import claim, holder
from tol.db.models import (
    Experiment,
    Individual,
    LearningRun,
    PopulationMember,
    Status,
    TrialRecord,
    now,
)
from tol.db.session import Database
from tol.evolution.experiment import ExperimentConfig, upgrade_stored
from tol.genome.graph import module_stats
from tol.genome.io import genome_facts, genome_from_dict
from tol.learn.config import RunConfig, accepted_sources, check_sources
from tol.learn.store import apply_outcome


def check_code(db: Database, exp: ExperimentConfig) -> None:
    """A finished experiment is reused (by a study) only if the code that made it is the
    code now, else one line naming the part."""
    with db.session() as s:
        row = s.scalars(select(Experiment).where(Experiment.name == exp.name)
                        .order_by(Experiment.id.desc())).first()
        if check_sources(row.sources, exp.sources(), f"stored experiment {exp.name!r} in "
                         f"{db.url}"):  # a change of code accepted: recorded beside the old
            row.sources = accepted_sources(row.sources, exp.sources())
            s.commit()


def start_experiment(db: Database, exp: ExperimentConfig, resume: bool,
                     exact: bool = False) -> tuple[int, int]:
    """(experiment id, last completed generation); a new experiment unless ``resume``.
    Either way this process holds the experiment's lease afterwards (see
    :mod:`tol.db.lease`): a resume of an experiment a live process runs is refused, so is
    one whose user code changed since; one under other package versions says so in a
    line, and is refused with ``exact``."""
    config = exp.stored()
    if resume:
        with db.session() as s:
            row = s.scalars(select(Experiment).where(Experiment.name == exp.name)
                            .order_by(Experiment.id.desc())).first()
        if row is None:
            raise InputError(f"no experiment {exp.name!r} to resume in {db.url}")
        what = f"experiment {exp.name!r} in {db.url}"
        changed = differences(upgrade_stored(row.config), config)
        extended = changed == ["generations"]  # more generations: it goes on as if planned
        if extended and exp.generations < row.generation:
            raise InputError(f"{what} has {row.generation} generations after generation 0 "
                             f"already: it cannot be cut to {exp.generations}")
        if changed and not extended:
            raise InputError(f"{what} was run with other settings ({', '.join(changed)}); "
                             "resume it with the same file and overrides (or more "
                             "--generations), or start a new one without --resume")
        accepted = check_sources(row.sources, exp.sources(), what)
        check_versions(row.versions, what, exact)
        claim(db, Experiment, row.id, what)
        with db.session() as s:
            row = s.get(Experiment, row.id)
            if row.status != Status.DONE or extended:  # else finished: nothing is left to do
                row.status = Status.RUNNING
            if extended:
                row.config = config  # the new length, as if it had been planned so
            if accepted:  # a change of code accepted: the new code beside the old
                row.sources = accepted_sources(row.sources, exp.sources())
            s.commit()
            return row.id, row.generation
    with db.session() as s:
        row = Experiment(name=exp.name, config=config, seed=exp.seed, lease=holder(),
                         heartbeat=now(), sources=exp.sources(),
                         versions=versions())
        s.add(row)
        s.commit()
        return row.id, -1


def stored_individuals(db: Database, exp_id: int, keys: list[str]) -> dict[str, Individual]:
    with db.session() as s:
        rows = s.scalars(select(Individual).where(Individual.experiment_id == exp_id,
                                                  Individual.key.in_(keys))).all()
        for r in rows:
            _ = r.genome  # load the relationship before the session closes
        return {r.key: r for r in rows}


def store_newborn(db: Database, exp_id: int, newborn, result, learn_config: dict,
                  failure: str | None = None) -> Individual:
    """One transaction: the genome, the individual, its learning run and its trials."""
    with db.session() as s:
        ind = _add_individual(s, db, exp_id, newborn)
        _add_learning(s, ind, newborn.generation, result, learn_config, failure)
        s.commit()
        _ = ind.genome
        return ind


def store_conceived(db: Database, exp_id: int, newborn) -> None:
    """An asynchronous newborn as it is conceived, before it learns: so that a resumed run
    learns it again instead of conceiving another one."""
    with db.session() as s:
        ind = _add_individual(s, db, exp_id, newborn)
        ind.status = Status.CONCEIVED
        s.commit()


def store_arrival(db: Database, exp_id: int, newborn, result, learn_config: dict,
                  arrival: int, failure: str | None = None) -> Individual:
    """One transaction: a conceived newborn's learning (or failure), in arrival order."""
    with db.session() as s:
        ind = s.scalars(select(Individual).where(Individual.experiment_id == exp_id,
                                                 Individual.key == newborn.key)).one()
        ind.arrival = arrival
        _add_learning(s, ind, newborn.generation, result, learn_config, failure)
        s.commit()
        _ = ind.genome
        return ind


def _add_individual(s, db: Database, exp_id: int, newborn) -> Individual:
    ind = Individual(
        experiment_id=exp_id, key=newborn.key,
        genome_id=db.genome_id(s, genome_facts(newborn.genome)),
        born=newborn.generation, parent1_id=newborn.parents[0],
        parent2_id=newborn.parents[1], origin=newborn.origin, inherited=newborn.inherited,
        initial=None if newborn.initial is None else newborn.initial.tolist(),
        **module_stats(newborn.genome))
    s.add(ind)
    s.flush()
    return ind


def _add_learning(s, ind: Individual, born: int, result, learn_config: dict,
                  failure: str | None) -> None:
    """The learned brain and its run and trials on ``ind``; without a result, the failure
    (a newborn that cannot learn dies at birth)."""
    ind.world = learn_config["world"]  # the world it learned in, its terrain seed drawn
    if result is None:
        ind.status, ind.failure, ind.died = Status.FAILED, failure, born
        return
    outcome = result.outcome
    ind.status, ind.fitness = Status.LEARNED, outcome.best_fitness
    ind.weights = [float(v) for v in outcome.best_weights]
    run = LearningRun(
        genome_id=ind.genome_id, individual_id=ind.id, robot=ind.key,
        learner=learn_config["learning"]["learner"], config=learn_config,
        seed=learn_config["seed"], budget=learn_config["learning"]["budget"], status=Status.DONE,
        finished_at=now(), sources=from_dict(RunConfig, learn_config).sources(),
        versions=versions())  # the code of its own generation's world
    apply_outcome(run, outcome)
    s.add(run)
    s.flush()
    s.add_all(TrialRecord(run_id=run.id, **t) for t in result.trials)


def best_trials(db: Database, individual: Individual, n: int) -> list[np.ndarray]:
    """The parameters of an individual's ``n`` best trials (its learning run's), best first."""
    with db.session() as s:
        run = s.scalar(select(LearningRun.id).where(LearningRun.individual_id == individual.id))
        if run is None:
            return []
        rows = s.scalars(select(TrialRecord.params).where(TrialRecord.run_id == run)
                         .order_by(TrialRecord.fitness.desc().nulls_last(), TrialRecord.index)
                         .limit(n)).all()
    return [np.array(p, dtype=float) for p in rows]


def record_generation(db: Database, exp_id: int, generation: int, alive: list[int],
                      died: list[int], rescored: dict[int, float] | None = None,
                      cells: dict[int, int] | None = None) -> None:
    """The population of a generation (with the fitness of members re-scored in a world
    other than the one they learned in, and each member's archive cell under MAP-Elites),
    the deaths it brought, the experiment's progress."""
    rescored, cells = rescored or {}, cells or {}
    with db.session() as s:
        s.add_all(PopulationMember(experiment_id=exp_id, generation=generation,
                                   individual_id=i, fitness=rescored.get(i),
                                   cell=cells.get(i)) for i in alive)
        for i in died:
            s.get(Individual, i).died = generation
        s.get(Experiment, exp_id).generation = generation
        s.commit()


def population_of(db: Database, exp_id: int, generation: int
                  ) -> tuple[list[Individual], dict[int, float]]:
    """A generation's members, and the fitness of those re-scored in its world: set on the
    (detached) members too, so that selection ranks them by the world they live in."""
    with db.session() as s:
        rows = s.execute(select(Individual, PopulationMember.fitness).join(
            PopulationMember, PopulationMember.individual_id == Individual.id).where(
            PopulationMember.experiment_id == exp_id,
            PopulationMember.generation == generation).order_by(Individual.id)).all()
        for r, _ in rows:
            _ = r.genome
        s.expunge_all()
    rescored = {r.id: f for r, f in rows if f is not None}
    for r, _ in rows:
        r.fitness = rescored.get(r.id, r.fitness)
    return [r for r, _ in rows], rescored


def finish_experiment(db: Database, exp_id: int, status: str, error: str | None = None) -> None:
    with db.session() as s:
        row = s.get(Experiment, exp_id)
        if not row.status == status == Status.DONE:  # a resume of a finished one keeps its end
            row.finished_at = now()
        row.status, row.error = status, error
        s.commit()


def genome_of(ind: Individual) -> nx.DiGraph:
    return genome_from_dict(ind.genome.graph)


def weights_of(ind: Individual) -> np.ndarray | None:
    return None if ind.weights is None else np.array(ind.weights, dtype=float)
