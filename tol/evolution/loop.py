"""The Triangle of Life, generation after generation.

Generation 0 is the seed genomes and random ones. Then, every generation: parents are
chosen by tournament, their genomes recombined and mutated into buildable children
(morphogenesis), each child gets its frame of reference and CPG and learns with the
BEA (infancy, in parallel behind an :class:`~tol.evolution.executor.Executor`), and
survivors are selected (mature life). Every random choice derives from the experiment
seed and the individual's identity (its generation and birth index), so the run is
the same with any number of workers and in any order of arrival; a killed run resumes
from the database and ends with the same population.
"""

from __future__ import annotations

import contextlib
import sys
import time
from collections import Counter
from collections.abc import Callable
from dataclasses import dataclass, field

import networkx as nx
import numpy as np
from sqlalchemy.exc import SQLAlchemyError

from tol.config import to_dict
from tol.db.lease import kept
from tol.db.models import Experiment, Individual
from tol.db.session import Database, genome_hash
from tol.errors import InputError
from tol.evolution.executor import Executor, WorkerLost
from tol.evolution.experiment import ExperimentConfig
from tol.evolution.infancy import InfancyJob, InfancyResult, learn_newborn
from tol.evolution.inheritance import inherit
from tol.evolution.reproduction import Birth, canonical, make_child
from tol.evolution.store import (
    finish_experiment,
    genome_of,
    population_of,
    record_generation,
    start_experiment,
    store_newborn,
    stored_individuals,
    weights_of,
)
from tol.genome.io import find_genome, genome_to_dict, load_genome
from tol.genome.random import random_genome
from tol.genome.validate import GenomeError
from tol.progress import clock, time_left

RETRIES = 1  # a newborn whose learning raised is tried once more, then marked failed
# A dead worker (a local one breaks its whole pool: every job in flight fails with it, the
# culprit and its innocent neighbours alike) or a lost Ray node gets more chances.
LOST_RETRIES = 3


@dataclass
class Newborn:
    """An individual before infancy: everything decided, nothing learned yet."""

    key: str
    generation: int
    index: int
    genome: nx.DiGraph
    parents: tuple[int | None, int | None]
    origin: str
    initial: np.ndarray | None
    inherited: int
    learn_seed: int


def rng_for(seed: int, generation: int, index: int, stream: int) -> np.random.Generator:
    """An individual's own random stream: (experiment seed, identity, purpose)."""
    return np.random.default_rng(np.random.SeedSequence([seed, generation, index, stream]))


def learn_seed(seed: int, generation: int, index: int) -> int:
    return int(np.random.SeedSequence([seed, generation, index, 3]).generate_state(1)[0])


def initial_newborns(exp: ExperimentConfig) -> list[Newborn]:
    out = []
    for k in range(exp.population.size):
        key = f"g0-i{k}"
        if k < len(exp.population.initial):
            g = load_genome(find_genome(exp.population.initial[k]))
            origin = f"seed:{g.graph.get('name', exp.population.initial[k])}"
        else:
            g = random_genome(rng_for(exp.seed, 0, k, 0), exp.population.random_modules, name=key)
            origin = "random"
        out.append(Newborn(key, 0, k, canonical(g, key), (None, None), origin, None, 0,
                           learn_seed(exp.seed, 0, k)))
    return out


def tournament(pop: list[Individual], size: int, rng: np.random.Generator,
               exclude: int | None = None) -> Individual:
    pool = [p for p in pop if p.id != exclude] or pop
    entrants = [pool[int(i)] for i in rng.integers(len(pool), size=size)]
    return max(entrants, key=rank_key)


def birth_order(ind: Individual) -> tuple[int, int]:
    """(generation, index) from the key "g3-i7": fixed, unlike database ids, which follow
    the order in which results arrived."""
    gen, index = ind.key[1:].split("-i")
    return int(gen), int(index)


def rank_key(ind: Individual) -> tuple[float, int, int]:
    """Best first: higher fitness, then the earlier-born (a deterministic tie-break)."""
    gen, index = birth_order(ind)
    return (ind.fitness if ind.fitness is not None else -np.inf, -gen, -index)


def offspring(exp: ExperimentConfig, pop: list[Individual], generation: int,
              failures: Counter) -> list[Newborn]:
    return [conceive(exp, pop, generation, k, failures)
            for k in range(exp.population.offspring)]


def conceive(exp: ExperimentConfig, pop: list[Individual], generation: int, k: int,
             failures: Counter) -> Newborn:
    """Newborn ``k`` of ``generation``: parents by tournament from ``pop``, their genomes
    recombined and mutated, their brains inherited; random only by the newborn's own
    streams."""
    pop = sorted(pop, key=birth_order)  # the same order however the population was loaded
    rng = rng_for(exp.seed, generation, k, 1)
    a = tournament(pop, exp.selection.tournament, rng)
    b = tournament(pop, exp.selection.tournament, rng, exclude=a.id)
    key = f"g{generation}-i{k}"
    try:
        birth = make_child(genome_of(a), genome_of(b) if b.id != a.id else None, rng,
                           exp.reproduction, name=key)
    except GenomeError:  # nothing buildable came of these parents: the first, unchanged
        failures["no buildable child: cloned the first parent"] += 1
        birth = Birth(canonical(genome_of(a), key), False, [])
    failures.update(birth.failures)
    origin = "crossover" if birth.crossover else "clone"
    if birth.mutations:
        origin += "+" + "+".join(birth.mutations)
    initial, inherited = None, 0
    if exp.reproduction.inherit:
        w, inherited = inherit(birth.genome, [(genome_of(a), weights_of(a)),
                                              (genome_of(b), weights_of(b))],
                               rng_for(exp.seed, generation, k, 2))
        initial = w if len(w) else None
    parents = (a.id, b.id if birth.crossover else None)
    return Newborn(key, generation, k, birth.genome, parents, origin, initial, inherited,
                   learn_seed(exp.seed, generation, k))


def job_of(exp: ExperimentConfig, n: Newborn) -> InfancyJob:
    run = exp.run_config(n.learn_seed, n.generation)
    return InfancyJob(n.key, genome_to_dict(n.genome), to_dict(run),
                      None if n.initial is None else [float(v) for v in n.initial])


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
            n = todo[i]
            cfg = jobs[i].learn
            if isinstance(result, InfancyResult):
                done[n.key] = store_newborn(db, exp_id, n, result, cfg)
                log(f"  {n.key}: fitness {result.outcome.best_fitness:.3f} ({n.origin}, "
                    f"{n.genome.number_of_nodes()} modules, {result.outcome.wall_seconds:.0f} s)")
            elif retry_allowed(attempts, n.key, result):
                retry.append(n)
                log(f"  {n.key}: learning failed ({type(result).__name__}: {result}); retrying")
            else:
                reason = f"{type(result).__name__}: {result}"
                done[n.key] = store_newborn(db, exp_id, n, None, cfg, failure=reason)
                log(f"  {n.key}: failed ({reason})")
        todo = retry
    return [done[n.key] for n in newborns], len(newborns) - len(stored)


def retry_allowed(attempts: Counter, key: str, error: BaseException) -> bool:
    """Whether a newborn whose learning ended in ``error`` gets another try (counted)."""
    if attempts[key] >= (LOST_RETRIES if isinstance(error, WorkerLost) else RETRIES):
        return False
    attempts[key] += 1
    return True


def survivors(exp: ExperimentConfig, pop: list[Individual], children: list[Individual]
              ) -> list[Individual]:
    viable = [c for c in children if c.fitness is not None]
    if exp.selection.survivors == "steady-state":
        return sorted(pop + viable, key=rank_key, reverse=True)[: exp.population.size]
    elite = sorted(pop, key=rank_key, reverse=True)[: exp.selection.elitism]
    fill = sorted(viable, key=rank_key, reverse=True)[: exp.population.size - len(elite)]
    if len(elite) + len(fill) < exp.population.size:  # too few viable children: keep more parents
        rest = [p for p in sorted(pop, key=rank_key, reverse=True) if p not in elite]
        fill += rest[: exp.population.size - len(elite) - len(fill)]
    return elite + fill


def describe(generation: int, pop: list[Individual], seconds: float) -> str:
    f = np.array([p.fitness for p in pop], dtype=float)
    bodies = len({p.genome_id for p in pop})
    return (f"generation {generation}: {len(pop)} alive, best {f.max():.3f}, mean "
            f"{f.mean():.3f}, median {np.median(f):.3f}, {bodies} distinct bodies "
            f"({seconds:.0f} s)")


@dataclass
class Pace:
    """How far an experiment is and how fast it goes: newborns learned out of all it will
    make, trials per second in this process, and the time left at that pace."""

    total: int
    trials_each: int
    done: int = 0
    learned_here: int = 0
    start: float = field(default_factory=time.perf_counter)

    def add(self, stored: int, learned: int) -> None:
        self.done += stored
        self.learned_here += learned

    def text(self) -> str:
        elapsed = time.perf_counter() - self.start
        rate = self.learned_here / elapsed if elapsed > 0 else 0.0
        left = time_left(self.learned_here, self.total - self.done, elapsed)
        return (f"{self.done}/{self.total} newborns, {rate * self.trials_each:.1f} trials/s, "
                f"about {clock(left)} left")


def evolve_generations(exp: ExperimentConfig, db: Database, exp_id: int, last: int,
                       executor: Executor, log: Callable[[str], None],
                       learner: Callable[[InfancyJob], InfancyResult], pace: Pace,
                       failures: Counter) -> None:
    """The generations after ``last``: each one's newborns learn, then survivors."""
    pop = population_of(db, exp_id, last)
    for gen in range(last + 1, exp.generations + 1):
        t = time.perf_counter()
        log(f"generation {gen}: {exp.population.offspring} newborns")
        children, learned = infancy(db, exp_id, exp, offspring(exp, pop, gen, failures),
                                    executor, log, learner)
        pace.add(len(children), learned)
        new = survivors(exp, pop, children)
        alive = {p.id for p in new}
        died = [p.id for p in pop + children if p.id not in alive]
        record_generation(db, exp_id, gen, [p.id for p in new], died)
        pop = new
        log(f"{describe(gen, pop, time.perf_counter() - t)}; {pace.text()}")


def evolve(exp: ExperimentConfig, db: Database, executor: Executor, resume: bool = False,
           log: Callable[[str], None] | None = None,
           learner: Callable[[InfancyJob], InfancyResult] = learn_newborn) -> int:
    """Run (or resume) an experiment; returns its id.

    ``learner`` is what a worker runs for each newborn (a picklable function).
    """
    log = log or (lambda m: sys.stderr.write(m + "\n"))
    exp_id, last = start_experiment(db, exp, resume)
    with kept(db, Experiment, exp_id):
        _evolve(exp, db, exp_id, last, executor, log, learner)
    return exp_id


def _evolve(exp: ExperimentConfig, db: Database, exp_id: int, last: int, executor: Executor,
            log: Callable[[str], None], learner: Callable[[InfancyJob], InfancyResult]
            ) -> None:
    from tol.evolution.asynchronous import evolve_asynchronously  # it builds on this module

    failures: Counter = Counter()
    pace = Pace(exp.population.size + exp.generations * exp.population.offspring,
                exp.learning.budget)
    try:
        if last < 0:
            t = time.perf_counter()
            log(f"experiment {exp_id} ({exp.name}): generation 0, {exp.population.size} newborns")
            pop, learned = infancy(db, exp_id, exp, initial_newborns(exp), executor, log,
                                   learner)
            pace.add(len(pop), learned)
            dead = [p.id for p in pop if p.fitness is None]
            pop = [p for p in pop if p.fitness is not None]
            if not pop:
                raise RuntimeError("no individual of generation 0 could learn")
            record_generation(db, exp_id, 0, [p.id for p in pop], dead)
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
            finish_experiment(db, exp_id, "interrupted" if isinstance(e, KeyboardInterrupt)
                              else "failed", f"{type(e).__name__}: {e}")
        raise
    finish_experiment(db, exp_id, "done")
