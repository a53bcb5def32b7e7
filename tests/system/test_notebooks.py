"""The analysis notebooks as Jupyter runs them: a real kernel started in notebooks/, on a
database the test makes, chosen by TOL_DB (nbclient, the `notebooks` extra)."""

from __future__ import annotations

import shutil

import pytest

from tests.cli import ROOT, one_generation, tol

nbformat = pytest.importorskip("nbformat", reason="pip install '.[notebooks]'")
nbclient = pytest.importorskip("nbclient", reason="pip install '.[notebooks]'")

NOTEBOOKS = ROOT / "notebooks"
CHANGE = '[[world.changes]]\ngeneration = 1\nterrain = "hills"\n'  # the world from generation 1


def execute(name: str, folder=NOTEBOOKS):
    """Run a notebook top to bottom in a kernel whose working directory is its folder."""
    nb = nbformat.read(folder / name, as_version=4)
    nbclient.NotebookClient(nb, timeout=300, kernel_name="python3",
                            resources={"metadata": {"path": str(folder)}}).execute()
    return nb


def text_of(nb) -> str:
    out = []
    for cell in nb.cells:
        for o in cell.get("outputs", []):
            out.append(o.get("text", "") + str(o.get("data", {}).get("text/plain", "")))
    return "\n".join(out)


def images_of(nb) -> int:
    return sum("image/png" in o.get("data", {}) for c in nb.cells for o in c.get("outputs", []))


def test_every_notebook_is_tested():
    assert {p.name for p in NOTEBOOKS.glob("*.ipynb")} == {"lineage_analysis.ipynb",
                                                           "compare_experiments.ipynb"}


@pytest.mark.slow
def test_lineage_notebook_runs_in_a_kernel(tmp_path, monkeypatch):
    exp = tmp_path / "nb.toml"
    exp.write_text(one_generation("nb", seed=2))
    db = tmp_path / "nb.db"
    assert tol("evolve", exp, "--db", db, "--quiet").code == 0
    monkeypatch.setenv("TOL_DB", str(db))
    nb = execute("lineage_analysis.ipynb")
    assert "experiment 1 (nb): done, 2 generations" in text_of(nb)
    assert "flat (directed) in generations 0-1" in text_of(nb)
    assert images_of(nb) == 2


@pytest.mark.slow
def test_compare_notebook_runs_on_a_study(tmp_path, monkeypatch):
    (tmp_path / "one.toml").write_text(one_generation("one", seed=1))
    (tmp_path / "two.toml").write_text(one_generation("two", seed=5) + CHANGE)
    study = tmp_path / "mini.toml"
    study.write_text(f'[study]\nexperiments = ["one.toml", "two.toml"]\nseeds = [1, 2]\n'
                     f'db = "{tmp_path / "mini.db"}"\noutput = "{tmp_path / "out"}"\n')
    assert tol("study", study).code == 0
    monkeypatch.setenv("TOL_DB", str(tmp_path / "mini.db"))
    nb = execute("compare_experiments.ipynb")
    text = text_of(nb)
    assert "{'one': 2, 'two': 2}" in text and images_of(nb) == 3
    assert "one: flat (directed) in generations 0-1" in text
    assert "two: flat (directed) in generations 0, hills (directed) in 1" in text


@pytest.mark.slow
def test_without_a_database_the_notebook_names_the_command(tmp_path, monkeypatch):
    monkeypatch.delenv("TOL_DB", raising=False)
    folder = tmp_path / "notebooks"
    folder.mkdir()
    shutil.copy(NOTEBOOKS / "lineage_analysis.ipynb", folder)
    with pytest.raises(nbclient.exceptions.CellExecutionError, match="tol evolve quick"):
        execute("lineage_analysis.ipynb", folder)
