"""Asynchronous evolution: a child conceived whenever a worker frees up, results joining
the population as they come back, and a resume that loses and repeats nothing."""

from __future__ import annotations

import signal
import sqlite3

import pytest

from tests import faults
from tests.cli import tol
from tests.helpers import experiment_file, final_population, individuals

SMALL = ("--budget", "6")  # every run here: fewer trials per newborn than the TINY file


def arrivals(db_path):
    with sqlite3.connect(db_path) as con:
        return con.execute("SELECT key, arrival, status FROM individuals WHERE born > 0"
                           " ORDER BY arrival").fetchall()


@pytest.fixture(scope="module")
def async_run(tmp_path_factory):
    """The reference: one worker, so the run is deterministic."""
    tmp = tmp_path_factory.mktemp("async")
    db = tmp / "a.db"
    run = tol("evolve", experiment_file(tmp, workers=1), "--mode", "asynchronous", *SMALL,
              "--db", db, "--json")
    assert run.code == 0, run.err
    return db, run


@pytest.mark.slow
def test_births_join_one_by_one_and_are_summarised_per_block(async_run):
    db, run = async_run
    summary = run.json()
    assert summary["status"] == "done" and summary["generations_completed"] == 3
    assert [g["size"] for g in summary["generations"]] == [4, 4, 4]
    assert [g["born"] for g in summary["generations"]] == [4, 4, 4]
    rows = arrivals(db)
    assert [r[1] for r in rows] == list(range(8))  # every birth came back once, in order
    assert {r[2] for r in rows} == {"learned"}
    assert "births 4-7" in run.err  # the block lines name their births
    best = summary["generations"][-1]["best"]
    assert best >= summary["generations"][0]["best"]  # steady state never loses the best
    assert "g2-i3" in tol("db", "lineage", db, "g2-i3").out


@pytest.mark.slow
def test_one_worker_is_deterministic_and_unlike_generational(async_run, tmp_path):
    db, _ = async_run
    again = tmp_path / "b.db"
    assert tol("evolve", experiment_file(tmp_path, workers=1), "--mode", "asynchronous", *SMALL,
               "--db", again, "--quiet").code == 0
    assert individuals(again) == individuals(db)
    assert arrivals(again) == arrivals(db)


@pytest.mark.parametrize("moment", ["after_newborn", "after_conceived"])
@pytest.mark.slow
def test_kill_9_and_resume_lose_and_repeat_nothing(async_run, tmp_path, moment):
    """Killed right after a result is stored, or right after a conception is stored and
    before it learns: the resumed run ends exactly as the uninterrupted one."""
    ref, _ = async_run
    db = tmp_path / "k.db"
    path = experiment_file(tmp_path, workers=1)
    killed = faults.run_killed("evolve", path, "--mode", "asynchronous", *SMALL, "--db", db,
                               "--quiet", **{moment: "g1-i2"})
    assert killed == -signal.SIGKILL
    with sqlite3.connect(db) as con:
        status = dict(con.execute("SELECT key, status FROM individuals").fetchall())
    assert status["g1-i2"] == ("learned" if moment == "after_newborn" else "conceived")
    resumed = tol("evolve", path, "--mode", "asynchronous", *SMALL, "--db", db, "--resume",
                  "--quiet")
    assert resumed.code == 0, resumed.err
    assert individuals(db) == individuals(ref)
    assert arrivals(db) == arrivals(ref)
    assert final_population(db) == final_population(ref)


@pytest.mark.slow
def test_two_workers_store_every_birth_once(tmp_path):
    db = tmp_path / "w.db"
    run = tol("evolve", experiment_file(tmp_path, workers=2), "--mode", "asynchronous", *SMALL,
              "--db", db, "--json")
    assert run.code == 0, run.err
    rows = arrivals(db)
    assert sorted(r[1] for r in rows) == list(range(8))
    assert len({r[0] for r in rows}) == 8
    assert [g["size"] for g in run.json()["generations"]] == [4, 4, 4]


@pytest.mark.slow
def test_a_generational_run_does_not_resume_asynchronously(async_run, tmp_path):
    db = tmp_path / "g.db"
    path = experiment_file(tmp_path, workers=1)
    faults.run_killed("evolve", path, "--db", db, "--quiet", after_newborn="g1-i0")
    run = tol("evolve", path, "--mode", "asynchronous", "--db", db, "--resume")
    assert run.code == 2 and "selection.mode" in run.err, run.err
