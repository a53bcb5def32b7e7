"""The configuration files of every kind tol reads, told apart by what they hold.

An experiment file (:mod:`tol.evolution.experiment`) and a comparison file
(:mod:`tol.comparison.config`, the one with a ``[compare]`` table) both carry the
``[learning]`` and ``[world]`` tables; the commands that learn, simulate or draw one body
(``tol learn``, ``tol simulate``, ``tol body``, ``tol report``) take them from either.
"""

from __future__ import annotations

from pathlib import Path

from tol.comparison.config import load_comparison
from tol.config import load_toml
from tol.evolution.experiment import load_experiment
from tol.learn.config import RunConfig
from tol.shipped import find_experiment


def load_learning(path: str | Path | None) -> RunConfig:
    """The learning settings of a comparison or experiment file, checked as the whole file
    is (a misspelt table anywhere is refused); the defaults without a file. The seed stays
    the default, for the caller to set."""
    if path is None:
        return RunConfig()
    path = find_experiment(path)
    data = load_toml(path, "configuration")
    whole = load_comparison(path) if "compare" in data else load_experiment(path)
    return RunConfig(whole.learning, whole.world, body=whole.body)
