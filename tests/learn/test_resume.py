"""Resuming: extending a finished experiment, and resuming under other package versions."""

from __future__ import annotations

import json
import sqlite3

import pytest

from tests.cli import assert_refused, one_generation, tol

SAME = "SELECT key, fitness, weights FROM individuals ORDER BY key"


def rows(db, sql):
    with sqlite3.connect(db) as con:
        return con.execute(sql).fetchall()


@pytest.mark.slow
def test_a_finished_experiment_is_extended_exactly(tmp_path):
    (tmp_path / "e.toml").write_text(one_generation("e", 5))
    two = tol("evolve", "e.toml", "--db", "whole.db", "--generations", "2", "--quiet",
                   cwd=tmp_path)
    assert two.code == 0, two.err
    one = tol("evolve", "e.toml", "--db", "grown.db", "--quiet", cwd=tmp_path)
    assert one.code == 0, one.err
    more = tol("evolve", "e.toml", "--db", "grown.db", "--generations", "2", "--resume",
                    "--quiet", cwd=tmp_path)
    assert more.code == 0, more.err
    assert rows(tmp_path / "grown.db", SAME) == rows(tmp_path / "whole.db", SAME)
    (stored,) = rows(tmp_path / "grown.db", "SELECT config FROM experiments")[0]
    assert json.loads(stored)["generations"] == 2
    shorter = tol("evolve", "e.toml", "--db", "grown.db", "--generations", "1",
                       "--resume", cwd=tmp_path)
    assert_refused(shorter, "has 2 generations after generation 0 already")


@pytest.mark.slow
def test_a_resume_under_other_versions_says_so_and_exact_refuses(tmp_path):
    (tmp_path / "e.toml").write_text(one_generation("v", 5))
    assert tol("evolve", "e.toml", "--db", "v.db", "--quiet", cwd=tmp_path).code == 0
    with sqlite3.connect(tmp_path / "v.db") as con:
        con.execute("UPDATE experiments SET versions = json_set(versions, '$.mujoco', '3.2.0')")
    exact = tol("evolve", "e.toml", "--db", "v.db", "--resume", "--exact", cwd=tmp_path)
    assert_refused(exact, "other package versions (mujoco 3.2.0 -> ", "requirements.lock")
    loose = tol("evolve", "e.toml", "--db", "v.db", "--resume", "--quiet", cwd=tmp_path)
    assert loose.code == 0, loose.err
    assert "note: experiment 'v'" in loose.err and "mujoco 3.2.0 -> " in loose.err
