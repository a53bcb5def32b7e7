"""The best individuals as files: each one's genome and weights, and the commands that
replay it, so a result can be watched again without the database."""

from __future__ import annotations

import shlex
from dataclasses import replace
from pathlib import Path
from typing import Any

from sqlalchemy import select

from tol.brain.weights import save_weights
from tol.config import from_dict, to_toml
from tol.db.models import TrialRecord
from tol.db.queries import BEST_N, best, experiment_id
from tol.db.session import Database
from tol.files import atomic_folder, file_stem, write_atomic
from tol.genome.io import genome_from_dict, save_genome
from tol.learn.config import RunConfig, upgrade_stored
from tol.places import EXPORT_FOLDER


def replay_config(db: Database, run_id: int, run: RunConfig) -> RunConfig:
    """The settings that replay a run's best trial: a run that drew its terrain per trial
    is replayed on the terrain of that trial."""
    if run.world.resample != "trial":
        return run
    with db.session() as s:
        seed = s.scalar(select(TrialRecord.world_seed).where(TrialRecord.run_id == run_id)
                        .order_by(TrialRecord.fitness.desc(), TrialRecord.index).limit(1))
    if seed is None:
        return run
    return replace(run, world=replace(run.world, terrain_seed=seed, resample="never"))


def export_best(db: Database, n: int = BEST_N, experiment: int | None = None,
                folder: str | Path | None = None) -> list[dict[str, Any]]:
    """Write the ``n`` best individuals' genome and weights files to ``folder`` (default
    :data:`EXPORT_FOLDER`); return them as :func:`tol.db.queries.best` does,
    with the files and the ``tol simulate`` and ``tol render`` commands in place of the
    genome."""
    exp = experiment_id(db, experiment)
    folder = Path(folder or EXPORT_FOLDER.format(id=exp))
    rows = best(db, n, exp)
    with atomic_folder(folder) as tmp:  # all the files or none
        for r in rows:
            stem = file_stem(r["key"])
            gfile, wfile = folder / f"{stem}.genome.json", folder / f"{stem}.weights.json"
            save_genome(genome_from_dict(r.pop("genome")), tmp / gfile.name)
            save_weights(tmp / wfile.name, r["weights"], genome=r["key"], fitness=r["fitness"],
                         individual=r["id"], learning_run=r["learning_run"])
            files = f"{shlex.quote(str(gfile))} --weights {shlex.quote(str(wfile))}"
            stored = r.pop("run_config")
            if stored is not None:  # the trial settings and the world it learned in
                cfile = folder / f"{stem}.trial.toml"
                run = replay_config(db, r["learning_run"], from_dict(RunConfig,
                                                                     upgrade_stored(stored)))
                write_atomic(tmp / cfile.name, to_toml(run))
                files += f" --config {shlex.quote(str(cfile))}"
                r["config_file"] = str(cfile)
            r["genome_file"], r["weights_file"] = str(gfile), str(wfile)
            r["simulate"] = f"tol simulate {files}"
            r["render"] = f"tol render {files} -o {shlex.quote(stem + '.webm')}"
    return rows
