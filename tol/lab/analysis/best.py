"""The best individuals as files: each one's replay file and genome, and the commands
that replay it, so a result can be watched again without the database."""

from __future__ import annotations

import hashlib
import shlex
from pathlib import Path
from typing import Any

import numpy as np

from tol.body import build_body
from tol.brain.weights import save_weights
from tol.core.errors import InputError
from tol.core.places import EXPORT_FOLDER
from tol.core.settings import from_dict
from tol.core.writing import atomic_folder, file_stem
from tol.db.rows import experiment_id
from tol.db.session import Database, absolute_url, sqlite_path
from tol.genome.io import genome_from_dict, save_genome
from tol.lab.analysis.queries import BEST_N, best
from tol.lab.analysis.terrain_swap import replay_on_worlds
from tol.learn.config import RunConfig, upgrade_stored
from tol.learn.replay_file import replay_command, scoring_config, write_replay
from tol.view.page import trial_settings, write_page
from tol.view.record import record_trial
from tol.view.show import PAGE_SUFFIX
from tol.view.stored import Watched


def export_folder(db: Database, experiment: int) -> Path:
    """The default folder of an experiment's best individuals: named after the database
    (its file's or its name's stem and a hash of its address), so the exports of two
    databases never share a folder."""
    url = absolute_url(db.url)
    path = sqlite_path(url)
    stem = file_stem(path.stem if path is not None else url.rsplit("/", 1)[-1].partition("?")[0])
    digest = hashlib.sha256(url.encode()).hexdigest()[:8]
    return Path(EXPORT_FOLDER.format(db=f"{stem}-{digest}", id=experiment))


def export_best(db: Database, n: int = BEST_N, experiment: int | None = None,
                folder: str | Path | None = None, view: bool = False,
                distinct: bool = False, terrains: list[str] | None = None
                ) -> list[dict[str, Any]]:
    """Write the ``n`` best individuals' replay files (genome, weights, the settings of
    the trial that scored, the code that made them: :mod:`tol.learn.replay_file`) and genome
    files to ``folder`` (default :func:`export_folder`), with ``view`` each one's 3-D
    replay page too (``KEY.view.html``), with ``distinct`` the best of each body only, with
    ``terrains`` each one replayed on those terrains first (stored; a replay refused for
    changed code leaves no files behind: :func:`replay_on_worlds`), its fitness on each as
    ``worlds``. Return them as :func:`tol.lab.analysis.queries.best` does, with the files
    and the ``tol simulate`` and ``tol render`` commands in place of the genome (and the
    page as ``view``)."""
    if n < 1:
        raise InputError("-n must be at least 1")
    if terrains and distinct:  # the replays are of the best individuals, not bodies
        raise InputError("replays on terrains are of the best individuals: not with distinct")
    exp = experiment_id(db, experiment)
    replays = replay_on_worlds(db, terrains, n, exp) if terrains else []
    folder = Path(folder or export_folder(db, exp))
    rows = best(db, n, exp, distinct)
    for r, w in zip(rows, replays, strict=bool(replays)):
        r["worlds"], r["learned_on"] = w["worlds"], w["learned_on"]
    with atomic_folder(folder) as tmp:  # all the files or none
        for r in rows:
            stem = file_stem(r["key"])
            gfile, wfile = folder / f"{stem}.genome.json", folder / f"{stem}.weights.json"
            stored, sources, made = r.pop("run_config"), r.pop("sources"), r.pop("versions")
            # the run's settings before the genome: they register the kinds of its [body]
            run = None if stored is None else from_dict(RunConfig, upgrade_stored(stored))
            genome = genome_from_dict(r.pop("genome"))
            save_genome(genome, tmp / gfile.name)
            meta = {"genome_key": r["key"], "individual": r["id"],
                    "learning_run": r["learning_run"]}
            if run is not None and sources is not None:  # the trial that scored, its code
                run = scoring_config(db, r["learning_run"], run)
                write_replay(tmp / wfile.name, genome, r["weights"], run, r["fitness"],
                             sources, made, **meta)
                files = shlex.quote(str(wfile))
            else:  # an individual stored without its run: weights and genome only
                save_weights(tmp / wfile.name, r["weights"], fitness=r["fitness"], **meta)
                files = f"{shlex.quote(str(gfile))} --weights {shlex.quote(str(wfile))}"
            r["genome_file"], r["weights_file"] = str(gfile), str(wfile)
            r["simulate"] = replay_command("simulate", files, sources)
            if view and run is not None:  # the page of the trial the stored fitness came from
                page = folder / f"{stem}{PAGE_SUFFIX}"
                watched = Watched(build_body(genome), np.array(r["weights"], dtype=float),
                                  run, float(r["fitness"]), r["key"])
                write_page(tmp / page.name, record_trial(watched.body, watched.params, run),
                           trial_settings(run), watched.stored, r["simulate"])
                r["view"] = str(page)
            r["render"] = replay_command("render", f"{files} -o {shlex.quote(stem + '.webm')}",
                                         sources)
    return rows
