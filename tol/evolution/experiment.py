"""Experiment files: the configuration tree of an evolution run, checked before it runs.

The tree's shape is the TOML file's: top-level keys, then ``[population]``,
``[selection]``, ``[reproduction]`` (``[reproduction.mutation]``), ``[learning]`` (with
``[learning.trial]``, ``[learning.trial.physics]``, ``[learning.bo]``, ``[learning.ea]``,
``[learning.bea]``), ``[world]`` and ``[execution]``. ``tol config --defaults`` prints
every key with its default and meaning.

Generation 0 is the initial population; ``generations`` more follow it. With
"generational" survivors the best ``elitism`` parents stay and offspring fill the rest;
"steady-state" keeps the best ``size`` of parents and offspring together (mu + lambda).
In the asynchronous mode (:mod:`tol.evolution.asynchronous`) the same number of
newborns is born, one at a time as workers free up, in blocks of ``offspring``.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

from tol.core.places import database_of
from tol.core.settings import (
    MAX_SEED,
    ConfigError,
    Node,
    fill_absent,
    from_dict,
    in_file,
    load_toml,
    setting,
    to_dict,
    today_names,
)
from tol.core.shipped import find_experiment
from tol.core.text import counted
from tol.evolution.config import (
    PARENTS,
    SURVIVORS,
    ReproductionConfig,
    SelectionConfig,
    operator_sources,
)
from tol.execution.base import ExecutionConfig
from tol.genome.kinds import BodyConfig
from tol.genome.names import SEED_ROBOTS, beside
from tol.learn.config import IMPLIED, LearningConfig, RunConfig, sources_of
from tol.trial.config import WorldConfig

# Keys that say where and how an experiment runs, not what it computes: a run may be
# resumed with other values of these.
WHERE = ("db", "execution")


MAX_POPULATION = 100_000  # individuals per generation; more is a typo, not an experiment
MAX_GENERATIONS = 1_000_000


@dataclass(frozen=True)
class PopulationConfig(Node):
    """Generation 0 and the size of every generation."""

    size: int = setting(8, "individuals alive in every generation", low=1, high=MAX_POPULATION)
    offspring: int = setting(8, "newborns per generation", low=1, high=MAX_POPULATION)
    initial: tuple[str, ...] = setting(SEED_ROBOTS,
                                       "seed genomes: files (beside this file first, then "
                                       "in the working folder) or shipped names; random "
                                       "ones fill the rest")
    random_modules: tuple[int, int] = setting((6, 16), "[min, max] modules of a random genome",
                                              low=1)

    def check(self) -> None:
        lo, hi = self.random_modules
        if lo > hi:
            raise ConfigError("random_modules", f"must be [min, max] with min <= max, got "
                              f"{list(self.random_modules)}")
        if len(self.initial) > self.size:
            raise ConfigError("initial", f"lists {len(self.initial)} genomes, more than size "
                              f"({self.size})")


@dataclass(frozen=True)
class ExperimentConfig(Node):
    """An evolution experiment: bodies and brains over generations."""

    name: str = setting("experiment", "the experiment's name in the database")
    seed: int = setting(0, "the experiment's random seed", low=0, high=MAX_SEED)
    generations: int = setting(5, "generations after generation 0", low=0, high=MAX_GENERATIONS)
    db: str = setting("", "database URL or SQLite file (empty: database/<name>.db)")
    body: BodyConfig = setting(BodyConfig, "module kinds of your own (registered first: "
                               "the genomes and growth settings below may use them)")
    population: PopulationConfig = setting(PopulationConfig, "generation 0 and sizes")
    selection: SelectionConfig = setting(SelectionConfig, "mating and survival")
    reproduction: ReproductionConfig = setting(ReproductionConfig, "morphogenesis")
    learning: LearningConfig = setting(LearningConfig, "infancy")
    world: WorldConfig = setting(WorldConfig, "the task")
    execution: ExecutionConfig = setting(ExecutionConfig, "where the work runs")

    def check(self) -> None:
        from tol.body.layout import check_genome  # here: building a body needs numpy

        pop, sel = self.population, self.selection
        if not self.name:
            raise ConfigError("name", "must not be empty")
        if pop.random_modules[1] > self.reproduction.max_modules:
            raise ConfigError("population.random_modules", f"max {pop.random_modules[1]} is "
                              "above reproduction.max_modules "
                              f"({self.reproduction.max_modules})")
        if sel.tournament > pop.size:
            raise ConfigError("selection.tournament", f"must be at most population.size "
                              f"({pop.size}), got {sel.tournament}")
        if sel.elitism > pop.size:
            raise ConfigError("selection.elitism", f"must be at most population.size "
                              f"({pop.size}), got {sel.elitism}")
        if sel.survivors == "generational" and sel.elitism + pop.offspring < pop.size:
            raise ConfigError("selection", "elitism + population.offspring must reach "
                              "population.size with generational survivors")
        for g in pop.initial:
            check_genome(g, "population.initial")
        for i, change in enumerate(self.world.changes):
            if change["generation"] > self.generations:
                raise ConfigError(f"world.changes[{i}].generation", f"{change['generation']} is "
                                  f"past the last generation ({self.generations})")

    @property
    def database(self) -> str:
        return self.db or database_of(self.name)

    def run_config(self, seed: int, generation: int) -> RunConfig:
        """A newborn's learning run: in the world of its generation (the changes up to
        it applied), its terrain seed its own where the experiment resamples per newborn."""
        return RunConfig(self.learning, self.world.at(generation).for_run(seed), seed,
                         self.body)

    def sources(self) -> dict[str, dict[str, Any]]:
        """The code of every part of the user's the experiment runs (scheduled worlds and
        module kinds included), resolved now: stored with it, checked on resume."""
        parts = {"parents": PARENTS.resolve(self.selection.parents)[1].to_dict(),
                 "survivors": SURVIVORS.resolve(self.selection.survivors)[1].to_dict()}
        return {**sources_of(self.learning, self.world, self.body), **parts,
                **operator_sources(self.reproduction)}

    def stored(self) -> dict[str, Any]:
        """What is stored with the experiment and compared on resume: what it computes."""
        return {k: v for k, v in to_dict(self).items() if k not in WHERE}


def upgrade_stored(stored: dict[str, Any]) -> dict[str, Any]:
    """An experiment's stored configuration as today's tree reads it: settings added since
    take the value that does what the experiment did then (settings whose default does
    what was done then, such as ``world.terrain``, take their default)."""
    # survivors kept their fitness across world changes before world_change existed; with
    # no change the setting does nothing, so such an experiment takes the default
    kept = "keep" if (stored.get("world") or {}).get("changes") else "rescore"
    data = fill_absent(today_names(ExperimentConfig, stored), {"selection.mode": "generational",
                                "selection.world_change": kept, **IMPLIED})
    try:
        return from_dict(ExperimentConfig, data).stored()
    except ConfigError:
        return data  # a tree this tol does not read: compared as stored, so it differs



def newborn_count(exp: ExperimentConfig) -> int:
    """How many newborns an experiment makes: generation 0, then its offspring per
    generation (each learns for ``learning.budget`` trials)."""
    return exp.population.size + exp.generations * exp.population.offspring


def plan(exp: ExperimentConfig) -> str:
    """What an experiment will do, in words: ``tol evolve`` says it before it starts, and
    the pages that describe the shipped experiments quote it (a test keeps them equal)."""
    pop, learning = exp.population, exp.learning
    seeds = list(pop.initial[:pop.size])
    named = ", ".join(seeds[:-1]) + f" and {seeds[-1]}" if len(seeds) > 1 else "".join(seeds)
    seeded = (f"seeded with {named}" if seeds else "of random bodies") + (
        f" and {counted(pop.size - len(seeds), 'random body', 'random bodies')}"
        if seeds and pop.size > len(seeds) else "")
    mode = "" if exp.selection.mode == "generational" else f" ({exp.selection.mode})"
    return (f"a population of {pop.size}{mode} {seeded}, {counted(exp.generations, 'generation')} "
            f"after generation 0 with {counted(pop.offspring, 'newborn')} each, every newborn "
            f"learning for {counted(learning.budget, 'trial')} of {learning.trial.duration:g} s "
            f"with {learning.learner}")


def load_experiment(path: str | Path) -> ExperimentConfig:
    """Read and check an experiment file; every problem names its key path.

    ``name`` defaults to the file's stem.
    """
    path = find_experiment(path)
    data = load_toml(path)
    data.setdefault("name", path.stem)
    population = data.get("population")
    if isinstance(population, dict) and isinstance(population.get("initial"), list):
        population["initial"] = [beside(g, path) for g in population["initial"]]
    return in_file(path, ExperimentConfig, data)

