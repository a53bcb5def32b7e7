"""The API reference's "From Python" snippets are the scripts in examples/: each runs, from a
folder outside the repository, and prints what it promises."""

from __future__ import annotations

import json
import os
import shlex
import subprocess
import sys

import pytest

from tests.cli import ROOT

EXPECT = {
    "trial.py": ["17 modules, 8 joints", "fitness"],
    "learn.py": ["best fitness", "after 20 trials"],
    "evolve.py": ["generation 0:", "generation 1:", "best: g", "its parents"],
}


@pytest.mark.parametrize("script", sorted(EXPECT))
@pytest.mark.slow
def test_example_runs_anywhere(script, tmp_path):
    env = dict(os.environ, MUJOCO_GL=os.environ.get("MUJOCO_GL", "egl"))
    run = subprocess.run([sys.executable, ROOT / "examples" / script], cwd=tmp_path,
                         capture_output=True, text=True, env=env, timeout=300)
    assert run.returncode == 0, run.stderr
    for needle in EXPECT[script]:
        assert needle in run.stdout, run.stdout
    assert list(tmp_path.iterdir()) == []  # nothing left behind in the working directory


def test_every_example_is_tested():
    assert {p.name for p in (ROOT / "examples").glob("*.py")} == set(EXPECT)
    assert {p.name for p in EXTENDING.glob("*.py")} == set(EXTENSIONS)


EXTENDING = ROOT / "examples" / "extending"
# each extension, defined in a folder of the user's, and how it is used
EXTENSIONS = {
    "random_search.py": (["tol", "learn", "gecko7", "--config", "random_search.toml",
                          "--db", "rs.db", "--quiet"], ["best fitness", "told 20"]),
    "eastward.py": (["tol", "evolve", "eastward.toml", "--quiet"], ["generations 0-1"]),
    "ramps.py": (["python", "ramps.py"], ["best fitness", "on ramps:ramps after 12 trials"]),
    "long_brick.py": (["python", "long_brick.py"], ["longlegs: 10 boxes, 3 hinges",
                                                    "individuals stored", "generations: 2"]),
    "lineage.py": (["tol", "evolve", "lineage.toml", "--quiet"], ["generations 0-2"]),
    "square_wave.py": (["tol", "learn", "gecko7", "--config", "square_wave.toml", "--db",
                        "sq.db", "--quiet"], ["run 1: best fitness", "after 20 evaluations"]),
}


@pytest.mark.parametrize("extension", sorted(EXTENSIONS))
@pytest.mark.slow
def test_an_extension_lives_in_the_users_folder(extension, tmp_path):
    import shutil

    folder = shutil.copytree(EXTENDING, tmp_path / "mine")
    command, expected = EXTENSIONS[extension]
    program = [sys.executable, "-m", "tol.cli.main"] if command[0] == "tol" else [sys.executable]
    env = dict(os.environ, MUJOCO_GL=os.environ.get("MUJOCO_GL", "egl"))
    run = subprocess.run([*program, *command[1:]], cwd=folder, capture_output=True, text=True,
                         env=env, timeout=600)
    assert run.returncode == 0, run.stderr
    for needle in expected:
        assert needle in run.stdout, run.stdout
    if extension == "eastward.py":  # the champion replays to its stored fitness
        best = subprocess.run([*program, "db", "best", "eastward.db", "-n", "1", "--json",
                               "--export", tmp_path / "best"], cwd=folder, capture_output=True,
                              text=True, env=env, timeout=300)
        (row,) = json.loads(best.stdout)
        # from another folder: the printed command names where the user code is found
        words = shlex.split(row["simulate"])
        given = dict(w.split("=", 1) for w in words[:words.index("tol")])
        assert given == {"PYTHONPATH": str(folder.resolve())}
        replay = subprocess.run([*program, *words[words.index("tol") + 1:], "--json"],
                                cwd=tmp_path, capture_output=True, text=True,
                                env={**env, **given}, timeout=300)
        out = json.loads(replay.stdout)
        assert out["task"] == "eastward:east" and "drift" in out
        assert out["stored_fitness"] == row["fitness"]
        assert out["fitness"] == pytest.approx(row["fitness"], abs=1e-12)
