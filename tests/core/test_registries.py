"""The contract of every registry, parametrised over what is registered: a new built-in
part is tested by registering it. (Learners: tests/learn/test_learners.py; brains:
tests/brain/test_brains.py; terrains: tests/core/test_plugins.py; module kinds:
tests/genome/test_module_kinds.py; the part of the user's of each kind: its own test module.)"""

from __future__ import annotations

import math

import networkx as nx
import numpy as np
import pytest

from tol.body import build_body
from tol.evolution.config import (
    CROSSOVERS,
    OPERATORS,
    PARENTS,
    SURVIVORS,
    GrowthConfig,
    MutationConfig,
    ReproductionConfig,
    SelectionConfig,
)
from tol.evolution.reproduction import make_child, mutate
from tol.evolution.selection import Member
from tol.genome.checks import validate
from tol.trial.config import TrialConfig, WorldConfig
from tol.trial.evaluate import Evaluator
from tol.trial.registry import TASKS
from tol.trial.result import SUMMARY_KEYS


def pool(n: int, seed: int = 3) -> list[Member]:
    fitness = np.random.default_rng(seed).normal(size=n)
    return [Member(i, f"g{i % 2}-i{i}", float(f), i % 2, 5, 2, 2, 2, (None, None), "random")
            for i, f in enumerate(fitness)]


@pytest.mark.parametrize("name", TASKS.names())
def test_every_task_scores_each_trial_finitely_and_the_same_way_twice(name, seed_bodies):
    params = np.random.default_rng(5).random((2, 13))
    trial, world = TrialConfig(duration=4.0), WorldConfig(task=name)
    first = Evaluator(seed_bodies["gecko7"], trial, world=world).evaluate(params)
    again = Evaluator(seed_bodies["gecko7"], trial, world=world).evaluate(params)
    for a, b in zip(first, again, strict=True):
        assert a.failure is None and math.isfinite(a.value)
        assert (a.value, a.score) == (b.value, b.score)
        assert not set(a.score) & set(SUMMARY_KEYS) - {"fitness"}


@pytest.mark.parametrize("name", PARENTS.names())
def test_every_parent_selection_picks_a_member_as_its_generator_says(name):
    members, selection = pool(6), SelectionConfig(parents=name)
    pick = PARENTS[name]
    picks = [pick(members, np.random.default_rng(s), selection) for s in range(20)]
    assert all(p in members for p in picks)
    assert picks == [pick(members, np.random.default_rng(s), selection) for s in range(20)]


@pytest.mark.parametrize("name", SURVIVORS.names())
def test_every_survivor_selection_keeps_the_best_and_size_distinct_members(name):
    parents, children = pool(4), pool(6, seed=4)
    children = [Member(10 + m.id, m.key, m.fitness, 1, 5, 2, 2, 2, (0, 1), "crossover")
                for m in children]
    got = SURVIVORS[name](parents, children, 4, SelectionConfig(survivors=name))
    assert len({m.id for m in got}) == len(got) == 4
    assert set(got) <= {*parents, *children}
    assert max([*parents, *children], key=lambda m: m.fitness) in got


@pytest.mark.parametrize("name", OPERATORS.names())
def test_every_mutation_changes_the_genome_when_it_applies_and_leaves_the_parent(
        name, seed_genomes):
    only = MutationConfig(**{op: float(op == name) for op in OPERATORS})
    parent = seed_genomes["spider9"]
    before = nx.node_link_data(parent, edges="links")
    child, done = mutate(parent, np.random.default_rng(2), only, GrowthConfig())
    assert done == [name]
    assert nx.node_link_data(child, edges="links") != before
    assert nx.node_link_data(parent, edges="links") == before
    again, _ = mutate(parent, np.random.default_rng(2), only, GrowthConfig())
    assert nx.utils.graphs_equal(child, again)


@pytest.mark.parametrize("name", CROSSOVERS.names())
def test_every_crossover_makes_a_buildable_child_of_both_parents(name, seed_genomes):
    config = ReproductionConfig(crossover=1.0, recombination=name,
                                mutation=MutationConfig(**dict.fromkeys(OPERATORS, 0.0)))
    a, b = seed_genomes["spider9"], seed_genomes["gecko7"]
    births = [make_child(a, b, np.random.default_rng(s), config) for s in range(6)]
    for birth in births:
        assert birth.crossover
        validate(birth.genome)
        build_body(birth.genome)
    again = make_child(a, b, np.random.default_rng(0), config)
    assert nx.utils.graphs_equal(births[0].genome, again.genome)
