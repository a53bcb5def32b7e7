"""Replay files: a learned controller with everything its trial needs, so it scores again.

A controller file (:mod:`tol.brain.weights`) holds weights; one that ``tol learn -o``,
``tol db best`` or a report writes also holds, under ``replay``, the genome, the settings
of the trial that scored (trial length, control rate, physics, the world with its options
and the terrain seed of that very trial) and the code that made it (sources and
versions). ``tol simulate FILE`` and ``tol render FILE`` need nothing else, refuse the
file if the user code it names has changed since, and print the stored fitness beside
the replayed one.
"""

from __future__ import annotations

import json
import os
import shlex
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

import networkx as nx
import numpy as np
from sqlalchemy import select

from tol.body import build_body
from tol.body.layout import Body
from tol.brain.brains import resolve_brain
from tol.brain.weights import load_weights, save_weights
from tol.core.errors import InputError
from tol.core.provenance import versions
from tol.core.settings import ConfigError, from_dict, to_dict
from tol.db.models import TrialRecord
from tol.db.session import Database
from tol.genome.io import genome_from_dict, genome_to_dict, load_genome
from tol.learn.config import RunConfig, check_sources, trial_sources, upgrade_stored

REPLAY = "replay"  # the key of a controller file's replay fields


@dataclass(frozen=True)
class Replay:
    """What a controller file holds: its weights and, when it is a replay file, the
    genome, the trial's settings, the code that made it and the fitness it scored."""

    path: Path
    weights: np.ndarray
    genome: nx.DiGraph | None = None
    run: RunConfig | None = None
    sources: dict[str, Any] | None = None
    fitness: float | None = None


def write_replay(path: str | Path, genome: nx.DiGraph, weights: np.ndarray, run: RunConfig,
                 fitness: float, sources: dict[str, Any] | None = None,
                 stored_versions: dict[str, str] | None = None, **meta: Any) -> Path:
    """Write a replay file: ``run`` is the settings of the trial that scored ``fitness``
    (its terrain seed included); ``sources`` and ``stored_versions`` the code that made
    it (default: the code now, for a run this process has just made)."""
    replay = {"genome": genome_to_dict(genome), "run": to_dict(run),
              "sources": run.sources() if sources is None else sources,
              "versions": versions() if stored_versions is None else stored_versions}
    return save_weights(path, weights, fitness=fitness, **meta, **{REPLAY: replay})


def read_replay(path: str | Path) -> Replay:
    """A controller file as a :class:`Replay`: the replay fields of a replay file, none
    for a plain weights file; a malformed field is one line naming it."""
    weights = load_weights(path)
    found = Path(path)
    try:
        data = json.loads(found.read_text(encoding="utf-8")) if found.is_file() else {}
    except (OSError, ValueError, RecursionError):  # a shipped name: load_weights found it
        data = {}
    fields = data.get(REPLAY) if isinstance(data, dict) else None
    if fields is None:
        return Replay(found, weights)
    if not isinstance(fields, dict):
        raise InputError(f"{path}: {REPLAY!r} must be an object")
    for key in ("genome", "run", "sources"):
        if not isinstance(fields.get(key), dict):
            raise InputError(f"{path}: {REPLAY}.{key} is missing or not an object")
    fitness = data.get("fitness")
    if isinstance(fitness, bool) or not isinstance(fitness, int | float):
        raise InputError(f"{path}: 'fitness' is missing or not a number")
    try:  # the run first: it registers the module kinds of its [body]
        run = from_dict(RunConfig, upgrade_stored(fields["run"]))
    except (ConfigError, InputError) as e:
        raise InputError(f"{path}: {REPLAY}.run: {e}") from None
    try:
        genome = genome_from_dict(fields["genome"])
    except InputError as e:
        raise InputError(f"{path}: {REPLAY}.genome: {e}") from None
    return Replay(found, weights, genome, run, fields["sources"], float(fitness))


def is_replay_file(arg: str | Path) -> bool:
    """Whether a command's GENOME argument is a replay file rather than a genome."""
    path = Path(arg)
    if path.suffix != ".json" or not path.is_file():
        return False
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, ValueError, RecursionError):
        return False
    return isinstance(data, dict) and REPLAY in data


def check_replay_code(replay: Replay, run: RunConfig) -> None:
    """A replay runs the code that made it: a brain, task or terrain of the user's
    changed since is refused in one line naming the part and both hashes."""
    if replay.sources is not None:
        check_sources(replay.sources, trial_sources(run.learning.trial, run.world),
                      f"replay file {replay.path}")


def replay_of(genome: str | Path, weights: str | Path | None
              ) -> tuple[nx.DiGraph | None, Replay | None]:
    """What a replay command's GENOME and ``--weights`` name: GENOME may itself be a
    replay file (its genome then comes from it); returns (the genome a replay file holds
    or None, the controller file read or None)."""
    if weights is None and is_replay_file(genome):
        weights = genome
    replay = None if weights is None else read_replay(weights)
    if replay is None or weights != genome:
        return None, replay
    return replay.genome, replay


@dataclass(frozen=True)
class Controller:
    """A controller ready to run: its body, weights and trial settings, the replay file it
    came from (None) and the fitness that file stored for these very settings (None if
    none, or if the settings differ: then the stored number is not this trial's)."""

    body: Body
    params: np.ndarray
    run: RunConfig
    replay: Replay | None = None
    stored: float | None = None


def controller(genome: str | Path, held: nx.DiGraph | None, replay: Replay | None,
               run: RunConfig, seed: int | None = None) -> Controller:
    """The controller that ``genome`` and :func:`replay_of`'s ``held`` genome and
    ``replay`` file name, on the trial settings ``run``: the replay file's weights (which
    must fit the body's brain), else a random controller from ``seed`` (default 0). A
    replay file whose user code changed since is refused (:func:`check_replay_code`)."""
    body = build_body(load_genome(genome) if held is None else held)
    n = resolve_brain(run.learning.trial.brain).n_params(body)
    if replay is None:
        params = np.random.default_rng(0 if seed is None else seed).random(n)
        return Controller(body, params, run)
    if len(replay.weights) != n:
        raise InputError(f"{replay.path}: {len(replay.weights)} weights, but this body's "
                         f"brain takes {n}")
    check_replay_code(replay, run)
    return Controller(body, replay.weights, run, replay,
                      replay.fitness if replay.run == run else None)


def scoring_config(db: Database, run_id: int, run: RunConfig) -> RunConfig:
    """The settings that replay a run's best trial: a run that drew its terrain per trial
    is replayed on the terrain of that trial."""
    if run.world.resample != "trial":
        return run
    with db.session() as s:
        seed = s.scalar(select(TrialRecord.world_seed).where(TrialRecord.run_id == run_id)
                        .order_by(TrialRecord.fitness.desc().nulls_last(), TrialRecord.index)
                        .limit(1))
    if seed is None:
        return run
    return replace(run, world=replace(run.world, terrain_seed=seed, resample="never"))


def export_run(db: Database, run_id: int, path: str | Path, **meta: Any) -> Path:
    """Write a stored learning run's best controller as a replay file (``tol learn -o``),
    with the settings of the trial that scored it and the code the run recorded."""
    from tol.learn.store import load_run

    run, genome, cfg, _ = load_run(db, run_id)
    if run.best_weights is None or run.best_fitness is None:
        raise InputError(f"learning run {run_id} in {db.url} has no best controller to write")
    return write_replay(path, genome, np.array(run.best_weights, dtype=float),
                        scoring_config(db, run_id, cfg), run.best_fitness, run.sources,
                        run.versions, genome_key=run.robot, learner=run.learner,
                        seed=run.seed, budget=run.budget, run_id=run_id, **meta)


def code_folders(sources: dict[str, Any] | None) -> list[str]:
    """The folders the user code of ``sources`` is imported from (the folder holding a
    module's top package), so that a replay command can name them wherever it runs."""
    folders: list[str] = []
    for source in (sources or {}).values():
        for m in (source, *source.get("helpers", ())):
            if m.get("file") and m.get("module"):
                folder = str(Path(m["file"]).parents[m["module"].count(".")])
                if folder not in folders:
                    folders.append(folder)
    return folders


def replay_command(verb: str, args: str, sources: dict[str, Any] | None) -> str:
    """``tol VERB ARGS``, with ``PYTHONPATH`` naming the folders of the user code it needs
    so that it runs from any folder (a report's, say)."""
    folders = code_folders(sources)
    prefix = f"PYTHONPATH={shlex.quote(os.pathsep.join(folders))} " if folders else ""
    return f"{prefix}tol {verb} {args}"
