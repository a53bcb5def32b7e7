"""The configuration files of every kind tol reads, told apart by what they hold.

An experiment file (:mod:`tol.evolution.experiment`), a comparison file
(:mod:`tol.lab.comparison.config`, the one with a ``[compare]`` table) and a study file
(:mod:`tol.lab.study.config`, with a ``[study]`` table). The first two both carry the
``[learning]`` and ``[world]`` tables; the commands that learn, simulate or draw one body
(``tol learn``, ``tol simulate``, ``tol body``, ``tol report``) take them from either.
"""

from __future__ import annotations

from pathlib import Path

from tol.core.settings import (
    SETTINGS_VARIABLE,
    ConfigError,
    environment_settings,
    has_key,
    load_toml,
    to_toml,
    toml_value,
)
from tol.core.shipped import find_experiment
from tol.evolution.experiment import ExperimentConfig, load_experiment
from tol.lab.comparison.config import ComparisonConfig, load_comparison
from tol.lab.study.config import StudyConfig, load_study
from tol.learn.config import RunConfig

# The kinds of settings file tol reads: each one's settings tree, and the table that tells
# it apart (an experiment has none of them)
FILE_KINDS: dict[str, tuple[type, str | None]] = {
    "experiment": (ExperimentConfig, None), "comparison": (ComparisonConfig, "compare"),
    "study": (StudyConfig, "study")}


def kind_of_file(data: dict) -> str:
    """Which kind a file's data is: the kind whose own table it has, else an experiment."""
    return next((kind for kind, (_, table) in FILE_KINDS.items() if table and table in data),
                "experiment")


def resolved(path: str | Path) -> str:
    """A file of any kind as TOML with every default filled in, checked as its command
    checks it (a study with the experiment files it names)."""
    path = find_experiment(path)
    kind = kind_of_file(load_toml(path, "configuration"))
    if kind == "comparison":
        return to_toml(load_comparison(path))
    if kind == "study":
        return to_toml(load_study(path)[0])
    return to_toml(load_experiment(path))


def template(kind: str = "experiment") -> str:
    """The default file of a kind, a comment on every key: what users copy."""
    return (f"# A {kind} file with every key at its default (tol config --defaults {kind}).\n"
            "# Keys left out of a file take these values.\n\n"
            + to_toml(FILE_KINDS[kind][0](), comments=True))


def load_learning(path: str | Path | None) -> RunConfig:
    """The learning settings of a comparison or experiment file, checked as the whole file
    is (a misspelt table anywhere is refused); the defaults without a file. The seed stays
    the default, for the caller to set."""
    if path is None:
        return RunConfig()
    path = find_experiment(path)
    data = load_toml(path, "configuration")
    whole = load_comparison(path) if kind_of_file(data) == "comparison" else \
        load_experiment(path)
    return RunConfig(whole.learning, whole.world, body=whole.body)


def environment_note() -> str | None:
    """What ``TOL_SET`` sets, as the line a command prints before it starts (None when
    unset). Each key must be one of some kind of file, so that a misspelt key is refused
    rather than set nowhere."""
    given = environment_settings()
    for key in given:
        if not any(has_key(cls, key) for cls, _ in FILE_KINDS.values()):
            raise ConfigError(f"{SETTINGS_VARIABLE} {key}", "a key of no settings file "
                              f"(kinds: {', '.join(FILE_KINDS)}); tol config --defaults KIND "
                              "lists their keys")
    if not given:
        return None
    shown = " ".join(f"{k}={toml_value(v)}" for k, v in given.items())
    return (f"note: {SETTINGS_VARIABLE} sets {shown} wherever this command's settings have "
            "them (they are stored as the settings that ran)")
