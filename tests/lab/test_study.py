"""``tol study``: experiment files as arms over seeds, resumable, with table and figures."""

from __future__ import annotations

import csv
from importlib.metadata import version

import cv2
import pytest

from tests.cli import assert_refused, tiny_experiment, tol
from tol.core.provenance import versions


def arm(name: str, inherit: str, budget: int) -> str:
    """A study's arm: a tiny experiment without a seed (the study gives it one)."""
    return tiny_experiment(name, seed=None, size=2, random_modules=(4, 6), budget=budget,
                           duration=1.0, switch_after=2, workers=None,
                           extra=f"[reproduction]\ninherit = {inherit}\n")


def study(tmp_path):
    (tmp_path / "arms").mkdir()
    for name, inherit, budget in (("learns", "true", 3), ("frozen", "true", 1)):
        (tmp_path / "arms" / f"{name}.toml").write_text(arm(name, inherit, budget))
    path = tmp_path / "s.toml"
    path.write_text(f"""[study]
experiments = ["arms/learns.toml", "arms/frozen.toml"]
seeds = [1, 2]
db = "{tmp_path / 's.db'}"
output = "{tmp_path / 'out'}"
[execution]
workers = 1
""")
    return path


@pytest.mark.slow
def test_a_study_runs_every_arm_and_seed_resumes_and_reports(tmp_path):
    path = study(tmp_path)
    run = tol("study", path)
    assert run.code == 0, run.err
    assert run.err.count("starting") == 4
    with open(tmp_path / "out" / "table.csv") as f:
        rows = list(csv.DictReader(f))
    assert {(r["arm"], r["generation"]) for r in rows} == {
        (a, g) for a in ("learns", "frozen") for g in ("0", "1")}
    frozen = [r for r in rows if r["arm"] == "frozen"]
    assert all(float(r["delta"]) == 0.0 for r in frozen)  # one trial: nothing learned
    assert all(r["seeds"] == "2" and float(r["modules"]) > 0 for r in rows)
    made = (tmp_path / "out" / "made.md").read_text()
    recorded = ", ".join(f"{k} {v}" for k, v in versions().items())  # tol's commit too
    assert made.startswith("Made by `tol study s` (") and \
        f"Its 4 experiments recorded: {recorded}." in made and f"mujoco {version('mujoco')}" in made
    for name in ("fitness", "delta", "traits"):
        img = cv2.imread(str(tmp_path / "out" / f"{name}.png"))
        assert img is not None and img.shape[1] > 300
    again = tol("study", path)
    assert again.code == 0 and "starting" not in again.err and "resuming" not in again.err
    assert "| learns | 1 |" in tol("study", path, "--report-only").out


def test_bad_study_files_are_refused(tmp_path):
    path = tmp_path / "bad.toml"
    path.write_text("[study]\nexperiments = []\n")
    assert_refused(tol("study", path), "at least one experiment file")
    path.write_text("[study]\nexperiments = ['missing.toml']\n")
    assert_refused(tol("study", path), "missing.toml")
    path.write_text("[study]\nexperiment = ['x.toml']\n")
    assert_refused(tol("study", path), "study.experiment: unknown key")


@pytest.mark.slow
def test_a_study_with_a_map_elites_arm_measures_every_arm_on_its_grid(tmp_path):
    (tmp_path / "arms").mkdir()
    grid = ('[selection]\nmode = "map_elites"\nparents = "uniform"\n[selection.archive]\n'
            'descriptors = ["limbs", "hinges"]\nbins = [3, 4]\nlow = [0, 0]\nhigh = [6, 12]\n')
    plain = arm("plain", "true", 2)
    (tmp_path / "arms" / "plain.toml").write_text(plain)
    (tmp_path / "arms" / "qd.toml").write_text(plain.replace('name = "plain"', 'name = "qd"')
                                               .replace("[population]", grid + "[population]"))
    path = tmp_path / "q.toml"
    path.write_text(f'[study]\nexperiments = ["arms/plain.toml", "arms/qd.toml"]\n'
                    f'seeds = [1, 2]\ndb = "{tmp_path / "q.db"}"\noutput = "{tmp_path / "out"}"\n'
                    "[execution]\nworkers = 1\n")
    run = tol("study", path, "--json")
    assert run.code == 0, run.err
    found = run.json()["quality_diversity"]
    assert set(found["arms"]) == {"plain", "qd"} and found["grid"]["bins"] == [3, 4]
    for v in found["arms"].values():
        assert all(0 < c <= 1 for c in v["coverage"]) and all(q > 0 for q in v["qd_score"])
    table = (tmp_path / "out" / "table.md").read_text()
    assert "## Quality diversity" in table and "Pairwise tests of the QD-score" in table
