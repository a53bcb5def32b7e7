"""Every shipped result can be replayed: the champion of each committed database (a
comparison's, a study's) and the main job's exported champion score again, now, exactly
what was stored."""

from __future__ import annotations

import gzip
import json
import shutil

import pytest

from tests.cli import ROOT, tol

PACKED = sorted((ROOT / "experiments" / "results").glob("*/*.db.gz"))


def test_the_studies_with_figures_ship_their_databases():
    assert {p.parent.name for p in PACKED} >= {"bea_vs_bo_vs_ea", "terrain",
                                               "quality_diversity", "lamarck_vs_darwin",
                                               "inheritance"}


@pytest.mark.slow
@pytest.mark.parametrize("packed", PACKED, ids=lambda p: p.parent.name)
def test_a_committed_database_replays_its_champion_to_its_stored_fitness(tmp_path, packed):
    from sqlalchemy import select

    from tol.db.models import LearningRun, Status
    from tol.db.session import open_database
    from tol.trial.evaluate import Evaluator
    from tol.view.stored import from_run

    path = tmp_path / packed.name.removesuffix(".gz")
    with gzip.open(packed) as src, path.open("wb") as dst:
        shutil.copyfileobj(src, dst)
    db = open_database(path, create=False, upgrade=True)  # a copy: migrated as tol reads it
    try:
        with db.session() as s:
            best = s.scalar(select(LearningRun.id).where(LearningRun.status == Status.DONE)
                            .order_by(LearningRun.best_fitness.desc()).limit(1))
        champion = from_run(db, best)
    finally:
        db.close()
    trial = champion.run
    replayed = Evaluator(champion.body, trial.learning.trial, world=trial.world
                         ).replay(champion.params).result
    assert champion.stored is not None and replayed.value == champion.stored


@pytest.mark.slow
def test_the_main_jobs_exported_champion_replays_to_its_stored_fitness():
    """Exported before replay files carried their trial: the weights file holds the
    fitness, the trial file the settings."""
    quick = ROOT / "experiments" / "results" / "quick"
    weights = quick / "g6-i0.weights.json"
    run = tol("simulate", quick / "g6-i0.genome.json", "--weights", weights,
              "--config", quick / "g6-i0.trial.toml", "--json")
    assert run.code == 0, run.err
    assert run.json()["fitness"] == json.loads(weights.read_text())["fitness"]


def test_the_gallery_shows_each_champion_with_its_genome_and_picture(tmp_path):
    """Every body of the docs' gallery has its genome file and picture committed, and the
    picture is the body of that genome: drawn again now, it looks the same."""
    import cv2
    import numpy as np

    from tol.body.layout import build_body
    from tol.genome.io import load_genome
    from tol.trial.config import WorldConfig
    from tol.trial.film import picture_body

    folder = ROOT / "experiments" / "results" / "gallery"
    shown = json.loads((folder / "gallery.json").read_text())
    assert len(shown) >= 12 and "python experiments/gallery.py" in (folder / "made.md").read_text()
    for c in shown:
        genome = load_genome(folder / c["picture"].replace(".png", ".genome.json"))
        assert genome.number_of_nodes() == c["modules"] and (folder / c["picture"]).is_file()
    flat = next(c for c in shown if c["terrain"] == "flat")
    again = tmp_path / "again.png"
    picture_body(build_body(load_genome(folder / flat["picture"].replace(".png", ".genome.json"))),
                 again, 320, 240, world=WorldConfig())
    a, b = cv2.imread(str(again)), cv2.imread(str(folder / flat["picture"]))
    assert a.shape == b.shape and np.abs(a.astype(int) - b).mean() < 1.0
