"""The README's "From Python" snippets are the scripts in examples/: each runs, from a
folder outside the repository, and prints what it promises."""

from __future__ import annotations

import os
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
