"""The bodies evolution found, for the docs' gallery: the champion of every experiment in
the committed study databases, pictured on the world it learned in.

    python experiments/gallery.py

Writes ``experiments/results/gallery/``: per experiment ``NAME.png`` and
``NAME.genome.json`` (the picture is ``tol body picture NAME.genome.json`` with the world
of the champion's trial), ``gallery.json`` (what the page shows) and ``made.md``. It
reads the databases from their committed ``.db.gz`` files and changes nothing else.
"""

from __future__ import annotations

import gzip
import json
import shutil
import tempfile
from pathlib import Path

from sqlalchemy import select

from tol.body.layout import build_body
from tol.core.provenance import made_by
from tol.core.settings import from_dict
from tol.db.models import Experiment
from tol.db.session import open_database
from tol.genome.io import genome_from_dict, save_genome
from tol.lab.analysis.queries import best
from tol.learn.config import RunConfig, upgrade_stored
from tol.trial.film import picture_body

RESULTS = Path(__file__).resolve().parent / "results"
OUT = RESULTS / "gallery"
SIZE = (320, 240)
DATABASES = ("terrain/terrain.db.gz", "quality_diversity/quality_diversity.db.gz")


def champions(packed: Path) -> list[dict]:
    """The champion of every experiment of a compressed database, with its genome and the
    world of its trial."""
    with tempfile.TemporaryDirectory() as tmp:
        db_file = Path(tmp) / "db.sqlite"
        with gzip.open(packed) as src, db_file.open("wb") as dst:
            shutil.copyfileobj(src, dst)
        db = open_database(db_file, create=False, upgrade=True)  # a copy: upgraded freely
        with db.session() as s:
            names = dict(s.execute(select(Experiment.id, Experiment.name)
                                   .order_by(Experiment.id)).all())
        out = []
        for exp in names:
            (top,) = best(db, 1, exp)
            run = from_dict(RunConfig, upgrade_stored(top["run_config"]))
            out.append({"experiment": names[exp], "key": top["key"], "fitness": top["fitness"],
                        "modules": top["modules"], "hinges": top["hinges"],
                        "terrain": run.world.terrain, "genome": top["genome"], "run": run,
                        "database": str(packed.relative_to(RESULTS.parent.parent))})
        db.close()
    return out


def main() -> None:
    OUT.mkdir(parents=True, exist_ok=True)
    shown = []
    for packed in DATABASES:
        for c in champions(RESULTS / packed):
            stem = f"{c['experiment']}_{c['key']}"
            genome = genome_from_dict(c.pop("genome"))
            save_genome(genome, OUT / f"{stem}.genome.json")
            picture_body(build_body(genome), OUT / f"{stem}.png", *SIZE,
                         world=c.pop("run").world)
            shown.append({**c, "picture": f"{stem}.png"})
    (OUT / "gallery.json").write_text(json.dumps(shown, indent=1) + "\n")
    (OUT / "made.md").write_text(
        "The champion of every experiment in the committed study databases "
        f"({', '.join(f'`experiments/results/{d}`' for d in DATABASES)}), pictured on the "
        "world of its trial; the pictures and genomes are `NAME_KEY.png` and "
        "`NAME_KEY.genome.json`.\n\n" + made_by("python experiments/gallery.py") + "\n")


if __name__ == "__main__":
    main()
