"""The analysis notebooks run, top to bottom, on a real lineage database."""

from __future__ import annotations

import json

import matplotlib

from tests.cli import ROOT, one_generation, tol

matplotlib.use("Agg")



def test_lineage_notebook_runs(tmp_path, monkeypatch):
    exp = tmp_path / "nb.toml"
    exp.write_text(one_generation("nb", seed=2))
    db = tmp_path / "nb.db"
    assert tol("evolve", exp, "--db", db, "--quiet").code == 0
    monkeypatch.setenv("TOL_DB", str(db))
    nb = json.loads((ROOT / "notebooks" / "lineage_analysis.ipynb").read_text())
    scope: dict = {}
    for cell in nb["cells"]:
        if cell["cell_type"] == "code":
            exec(compile("".join(cell["source"]), "notebook", "exec"), scope)
    assert scope["s"]["generations_completed"] == 2
    assert len(scope["fitness"]) == 6
