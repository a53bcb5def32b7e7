"""Newborns: who is born, of whom, with what genome and brain, decided before infancy.

Every random choice derives from the experiment seed and the newborn's identity (its
generation and birth index), so a newborn is the same whichever process makes it, in
whatever order, and a resumed run makes the same ones again.
"""

from __future__ import annotations

from collections import Counter
from collections.abc import Callable
from dataclasses import dataclass

import networkx as nx
import numpy as np

from tol.body.random import random_genome
from tol.brain.brains import resolve_brain
from tol.core.settings import to_dict
from tol.db.models import Individual
from tol.evolution.experiment import ExperimentConfig
from tol.evolution.infancy import InfancyJob
from tol.evolution.inheritance import inherit
from tol.evolution.reproduction import Birth, canonical, make_child
from tol.evolution.selection import Member, birth_order, pick_parents
from tol.evolution.store import genome_of, weights_of
from tol.genome.checks import GenomeError
from tol.genome.io import genome_to_dict, load_genome


@dataclass
class Newborn:
    """An individual before infancy: everything decided, nothing learned yet."""

    key: str
    generation: int
    index: int
    genome: nx.DiGraph
    parents: tuple[int | None, int | None]
    origin: str
    initial: np.ndarray | None  # (points, weights) its learning starts from: inherited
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
            g = load_genome(exp.population.initial[k])
            origin = f"seed:{g.graph.get('name', exp.population.initial[k])}"
        else:
            g = random_genome(rng_for(exp.seed, 0, k, 0), exp.population.random_modules,
                              exp.reproduction.growth.kinds or None, name=key)
            origin = "random"
        out.append(Newborn(key, 0, k, canonical(g, key), (None, None), origin, None, 0,
                           learn_seed(exp.seed, 0, k)))
    return out


def offspring(exp: ExperimentConfig, pop: list[Individual], generation: int,
              failures: Counter, samples: Samples | None = None) -> list[Newborn]:
    return [conceive(exp, pop, generation, k, failures, samples)
            for k in range(exp.population.offspring)]


Samples = Callable[[Individual, int], list[np.ndarray]]  # an individual's n best trials


def conceive(exp: ExperimentConfig, pop: list[Individual], generation: int, k: int,
             failures: Counter, samples: Samples | None = None) -> Newborn:
    """Newborn ``k`` of ``generation``: parents by the experiment's parent selection (a
    tournament unless it says otherwise) from ``pop``, their genomes
    recombined and mutated, what its learning starts from inherited (the parents' learned
    weights, their best trials from ``samples``, or both, as ``reproduction.inherit``
    says); random only by the newborn's own streams."""
    pop = sorted(pop, key=birth_order)  # the same order however the population was loaded
    rng = rng_for(exp.seed, generation, k, 1)
    by_id = {p.id: p for p in pop}
    first, second = pick_parents(exp.selection, [Member.of(p) for p in pop], rng)
    a, b = by_id[first.id], by_id[second.id]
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
    repro, points, inherited = exp.reproduction, [], 0
    brain = resolve_brain(exp.learning.trial.brain)
    if repro.weights:
        w, inherited = inherit(birth.genome, [(genome_of(a), weights_of(a)),
                                              (genome_of(b), weights_of(b))],
                               rng_for(exp.seed, generation, k, 2), brain)
        points.append(w)
    if repro.inherits_samples and samples is not None:
        # each parent's best trials, carried over onto the child's brain by place
        srng = rng_for(exp.seed, generation, k, 4)
        for parent in (a, b) if birth.crossover else (a,):
            taken = 0  # a parent's learned weights are one of its best trials: not twice
            for x in samples(parent, repro.samples + 1):
                mapped = inherit(birth.genome, [(genome_of(parent), x)], srng, brain)[0]
                if taken < repro.samples and not any(np.array_equal(mapped, p)
                                                     for p in points):
                    points.append(mapped)
                    taken += 1
    initial = np.array(points) if points and len(points[0]) else None
    parents = (a.id, b.id if birth.crossover else None)
    return Newborn(key, generation, k, birth.genome, parents, origin, initial, inherited,
                   learn_seed(exp.seed, generation, k))


def job_of(exp: ExperimentConfig, n: Newborn) -> InfancyJob:
    run = exp.run_config(n.learn_seed, n.generation)
    return InfancyJob(n.key, genome_to_dict(n.genome), to_dict(run),
                      None if n.initial is None else n.initial.tolist())


def newborn_of(exp: ExperimentConfig, ind: Individual) -> Newborn:
    """A stored conception as it was conceived."""
    gen, k = birth_order(ind)
    initial = None if ind.initial is None else np.atleast_2d(np.array(ind.initial, dtype=float))
    return Newborn(ind.key, gen, k, genome_of(ind), (ind.parent1_id, ind.parent2_id),
                   ind.origin, initial, ind.inherited, learn_seed(exp.seed, gen, k))
