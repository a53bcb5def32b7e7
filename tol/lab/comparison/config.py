"""Comparison files: which robots, learners and seeds, and the learning settings they share.

    [compare]    name, robots, learners, seeds, db, output
    [learning]   as in an experiment file (budget, trial, bo, ea, bea); ``learner`` is
                 replaced by each of ``compare.learners``
    [world]      the task
    [execution]  workers (each learning run is one job)
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from pathlib import Path
from typing import ClassVar

from tol.core.errors import InputError
from tol.core.places import REPETITION_SEEDS, RESULTS, database_of, results_of
from tol.core.settings import MAX_SEED, ConfigError, Node, in_file, load_with_table, setting
from tol.core.shipped import EXPERIMENTS, find, find_experiment
from tol.execution.base import ExecutionConfig
from tol.genome.kinds import BodyConfig
from tol.genome.names import SEED_ROBOTS, beside
from tol.learn.base import LEARNERS
from tol.learn.config import LearningConfig, RunConfig
from tol.trial.config import WorldConfig


@dataclass(frozen=True)
class CompareConfig(Node):
    """What is compared, and where the runs and the report go."""

    RENAMED: ClassVar[dict[str, str]] = {"algorithms": "learners"}  # old name -> new

    name: str = setting("", "the comparison's name (empty: the file's name)")
    robots: tuple[str, ...] = setting(SEED_ROBOTS,
                                      "genomes: files (beside this file first, then in "
                                      "the working folder) or shipped names")
    learners: tuple[str, ...] = setting(("bea", "bo", "ea"), "learners to compare (the "
                                        "first is set against the others in the table)")
    seeds: tuple[int, ...] = setting(REPETITION_SEEDS, "one run per robot, learner and seed", low=0,
                                     high=MAX_SEED)
    db: str = setting(database_of("compare"), "database URL or SQLite file of the runs")
    output: str = setting("", "folder of the table and figures (empty: "
                          f"{RESULTS}/<name>)")
    against: tuple[str, ...] = setting((), "other comparison files whose stored runs of "
                                       "these learners the table sets against these (the "
                                       "same learner with other settings)")

    def check(self) -> None:
        for key in ("robots", "learners", "seeds"):
            if not getattr(self, key):
                raise ConfigError(key, "must not be empty")
        for a in self.learners:
            try:
                LEARNERS.check(a)
            except InputError as e:
                raise ConfigError("learners", str(e)) from None
        if len(set(self.learners)) < len(self.learners):
            raise ConfigError("learners", "each learner at most once")
        for other in self.against:
            if find(other, EXPERIMENTS, ".toml") is None:
                raise ConfigError("against", f"no comparison file {other!r}")


@dataclass(frozen=True)
class ComparisonConfig(Node):
    """A comparison of learners (``tol compare``)."""

    compare: CompareConfig = setting(CompareConfig, "what is compared")
    learning: LearningConfig = setting(LearningConfig, "the settings every learner shares")
    world: WorldConfig = setting(WorldConfig, "the task")
    body: BodyConfig = setting(BodyConfig, "module kinds of your own")
    execution: ExecutionConfig = setting(ExecutionConfig, "where the runs run")

    def check(self) -> None:
        from tol.body.layout import check_genome  # here: building a body needs numpy

        for r in self.compare.robots:  # here, once [body] has registered its kinds
            check_genome(r, "compare.robots")

    @property
    def robot_names(self) -> list[str]:
        """The robots as their learning runs name them (a genome's own name)."""
        from tol.genome.io import load_genome  # here: reading a genome needs networkx

        return [str(load_genome(r).graph.get("name", r))
                for r in self.compare.robots]

    @property
    def output(self) -> Path:
        return Path(self.compare.output) if self.compare.output else \
            results_of(self.compare.name)

    def run_config(self, learner: str, seed: int) -> RunConfig:
        return RunConfig(replace(self.learning, learner=learner), self.world, seed,
                         self.body)


def load_comparison(path: str | Path) -> ComparisonConfig:
    """Read and check a comparison file; errors name the file and the key path."""
    path = find_experiment(path)
    data = load_with_table(path, "compare", "comparison")
    table = data["compare"]
    if isinstance(table, dict) and isinstance(table.get("robots"), list):
        table["robots"] = [beside(g, path) for g in table["robots"]]  # beside the file first
    return in_file(path, ComparisonConfig, data)
