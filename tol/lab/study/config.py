"""Study files: experiment files as the arms of a study, repeated over seeds.

    [study]      name, experiments (files, one arm each), seeds, db, output
    [execution]  where the newborns learn (replaces each experiment's own)
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from tol.core.errors import InputError
from tol.core.places import REPETITION_SEEDS, RESULTS, database_of, results_of
from tol.core.settings import (
    MAX_SEED,
    ConfigError,
    Node,
    flatten,
    in_file,
    load_with_table,
    override,
    setting,
    to_dict,
)
from tol.core.shipped import find_experiment
from tol.evolution.experiment import ExperimentConfig, load_experiment
from tol.execution.base import ExecutionConfig
from tol.sim.terrains import check_terrain_name


@dataclass(frozen=True)
class StudyTable(Node):
    """The arms, the repetitions, and where runs and results go."""

    name: str = setting("", "the study's name (empty: the file's name)")
    experiments: tuple[str, ...] = setting((), "experiment files, one arm each (relative to "
                                           "the study file)")
    seeds: tuple[int, ...] = setting(REPETITION_SEEDS, "one repetition of every arm per seed",
                                     low=0, high=MAX_SEED)
    db: str = setting("", "database URL or SQLite file (empty: database/<name>.db)")
    output: str = setting("", "folder of the table and figures (empty: "
                          f"{RESULTS}/<name>)")
    worlds: tuple[str, ...] = setting((), "terrains every repetition's champion is replayed "
                                      "on (the table of champions across worlds)")

    def check(self) -> None:
        if not self.seeds:
            raise ConfigError("seeds", "must not be empty")
        for w in self.worlds:
            try:
                check_terrain_name(w)
            except InputError as e:
                raise ConfigError("worlds", str(e)) from None


@dataclass(frozen=True)
class StudyConfig(Node):
    """A study (``tol study``)."""

    study: StudyTable = setting(StudyTable, "the arms and repetitions")
    execution: ExecutionConfig = setting(ExecutionConfig, "where the newborns learn")

    @property
    def database(self) -> str:
        return self.study.db or database_of(self.study.name)

    @property
    def output(self) -> Path:
        return Path(self.study.output) if self.study.output else results_of(self.study.name)


@dataclass(frozen=True)
class Arm:
    """One experiment file of a study, as loaded."""

    name: str
    experiment: ExperimentConfig

    def repetition(self, study: StudyConfig, seed: int) -> ExperimentConfig:
        """The arm's experiment for one seed, in the study's database and executor."""
        return override(self.experiment, {
            "name": f"{self.name}-seed{seed}", "seed": seed, "db": study.database,
            **flatten(to_dict(study.execution), "execution")})


def load_study(path: str | Path) -> tuple[StudyConfig, list[Arm]]:
    """Read a study file and every experiment file it names (relative to it)."""
    path = find_experiment(path)
    cfg = in_file(path, StudyConfig, load_with_table(path, "study", "study"))
    if not cfg.study.experiments:
        raise InputError(f"{path}: study.experiments must name at least one experiment file")
    arms = []
    for file in cfg.study.experiments:
        exp = load_experiment(Path(path).parent / file)
        if exp.name in {a.name for a in arms}:
            raise InputError(f"{path}: two arms are named {exp.name!r}")
        arms.append(Arm(exp.name, exp))
    return cfg, arms
