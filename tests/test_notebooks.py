"""The analysis notebooks run, top to bottom, on a real lineage database."""

from __future__ import annotations

import json

import matplotlib

from tests.cli import ROOT, tol

matplotlib.use("Agg")

TINY = """
name = "nb"
seed = 2
generations = 1
[population]
size = 3
offspring = 3
initial = ["gecko7"]
random_modules = [5, 8]
[learning]
budget = 6
[learning.trial]
duration = 2.0
[learning.bea]
switch_after = 4
[execution]
workers = 1
"""


def test_lineage_notebook_runs(tmp_path, monkeypatch):
    exp = tmp_path / "nb.toml"
    exp.write_text(TINY)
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
