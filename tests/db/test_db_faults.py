"""The database under faults: a run a live process holds, a read-only medium, a full
disk. Real processes, real SQLite files, real (tmpfs) file systems."""

from __future__ import annotations

import shutil
import sqlite3
import subprocess
import sys
import time
from pathlib import Path

import pytest

from tests import faults
from tests.cli import ROOT, assert_refused, one_generation, tol, tol_started
from tests.helpers import experiment_file, final_population, individuals


def wait_for_lease(db: Path, table: str, proc: subprocess.Popen) -> int:
    """The id of the row that ``proc`` holds, once it holds it."""
    deadline = time.monotonic() + 120
    while time.monotonic() < deadline:
        assert proc.poll() is None, "the first process ended early"
        if db.exists():
            with sqlite3.connect(db) as con:
                try:
                    row = con.execute(f"SELECT id FROM {table} WHERE lease LIKE ?",
                                      (f"%:{proc.pid}",)).fetchone()
                except sqlite3.OperationalError:  # the schema is still being made
                    row = None
            if row:
                return row[0]
        time.sleep(0.1)
    raise AssertionError("the first process never took its lease")


@pytest.mark.slow
def test_a_second_resume_of_a_live_run_is_refused_and_a_dead_holder_is_not(tmp_path):
    path = experiment_file(tmp_path, workers=1)
    db = tmp_path / "lease.db"
    first = tol_started("evolve", path, "--db", db, "--generations", "40", "--quiet")
    try:
        wait_for_lease(db, "experiments", first)
        again = tol("evolve", path, "--db", db, "--generations", "40", "--resume")
        assert_refused(again, "is being run by process", str(first.pid))
    finally:
        first.kill()
        first.wait()
    # its holder is dead (kill -9): the lease is free at once, the resume runs
    resumed = faults.run_killed("evolve", path, "--db", db, "--generations", "40", "--quiet",
                                "--resume", after_newborn="g1-i0")
    with sqlite3.connect(db) as con:
        keys = [k for (k,) in con.execute("SELECT key FROM individuals")]
    assert resumed < 0 and "g1-i0" in keys

    learner = tol_started("learn", "gecko7", "--budget", "5000", "--duration", "2", "--db",
                    tmp_path / "learn.db", "--quiet")
    try:
        run_id = wait_for_lease(tmp_path / "learn.db", "learning_runs", learner)
        again = tol("learn", "--resume", run_id, "--db", tmp_path / "learn.db")
        assert_refused(again, f"learning run {run_id}", "is being run by process")
    finally:
        learner.kill()
        learner.wait()


@pytest.mark.slow
@faults.AS_ROOT
def test_reading_commands_work_on_a_read_only_medium(tmp_path, tmpfs):
    exp = tmp_path / "ro.toml"
    exp.write_text(one_generation("ro", seed=6))
    db = tmpfs / "ro.db"
    assert tol("evolve", exp, "--db", db, "--quiet").code == 0
    subprocess.run(["mount", "-o", "remount,ro", tmpfs], check=True)
    before = db.read_bytes()
    summary = tol("db", "summary", db, "--json")
    assert summary.code == 0, summary.err
    assert len(summary.json()["generations"]) == 2
    assert tol("db", "lineage", db, "g1-i0").code == 0
    best = tol("db", "best", db, "--export", tmp_path / "best")
    assert best.code == 0, best.err
    assert tol("db", "export", db, "-o", tmp_path / "tables").code == 0
    assert_refused(tol("learn", "gecko7", "--budget", "2", "--db", db), "cannot write", str(db))
    # commands that would store into it say so before any work, not at their first commit
    for writing in (["db", "best", db, "--worlds", "hills"], ["learn", "--resume", "1", "--db", db],
                    ["evolve", exp, "--db", db, "--resume", "--generations", "2"]):
        assert_refused(tol(*writing), f"database sqlite:///{db} is read-only here")
    assert db.read_bytes() == before and sorted(p.name for p in tmpfs.iterdir()) == ["ro.db"]


@faults.AS_ROOT
@pytest.mark.slow
def test_a_full_disk_stops_a_run_in_one_line_and_it_resumes_exactly(tmp_path, tmpfs):
    path = experiment_file(tmp_path, workers=1)
    ref = tmp_path / "ref.db"
    assert tol("evolve", path, "--db", ref, "--quiet").code == 0
    filler = tmpfs / "filler"
    db = tmpfs / "full.db"
    run = faults.run_signalled("evolve", path, "--db", db, "--quiet", after_newborn="g1-i1",
                               fill=filler)
    assert run.returncode == 1 and "Traceback" not in run.stderr, run.stderr
    assert len(run.stderr.strip().splitlines()) == 1 and "disk is full" in run.stderr
    assert shutil.disk_usage(tmpfs).free < 4096  # it was full
    filler.unlink()
    resumed = tol("evolve", path, "--db", db, "--resume", "--quiet")
    assert resumed.code == 0, resumed.err
    assert individuals(db) == individuals(ref)
    assert final_population(db) == final_population(ref)


def test_opening_a_database_keeps_the_locks_sqlite_holds_on_it(tmp_path):
    """Opening checks the file under a lock of its own; were that lock taken on the file
    itself, closing it would drop this process's SQLite locks, and another process closing
    its last connection would then delete the WAL index under this one."""
    from sqlalchemy import text

    from tol.db.session import open_database

    path = tmp_path / "locks.db"
    db = open_database(str(path))
    with db.engine.connect() as con:  # a connection that stays open in the pool
        con.execute(text("SELECT 1"))
    open_database(str(path)).engine.dispose()  # a second open in this process
    code = ("import sys; from tol.db.session import open_database; "
            "open_database(sys.argv[1]).engine.dispose()")
    subprocess.run([sys.executable, "-c", code, str(path)], check=True, cwd=ROOT)
    assert Path(f"{path}-shm").exists(), "another process deleted the WAL index in use"
    db.engine.dispose()


@pytest.mark.slow
def test_a_lock_held_past_the_busy_timeout_is_one_line(tmp_path):
    db = tmp_path / "busy.db"
    assert tol("learn", "gecko7", "--budget", "2", "--duration", "1", "--db", db,
               "--quiet").code == 0
    holder = sqlite3.connect(db, isolation_level=None)
    try:
        holder.execute("BEGIN IMMEDIATE")  # another process is writing, and keeps at it
        run = tol("learn", "gecko7", "--budget", "2", "--duration", "1", "--db",
                  f"sqlite:///{db}?timeout=0.5", "--quiet")
    finally:
        holder.execute("ROLLBACK")
        holder.close()
    assert run.code == 1 and "Traceback" not in run.err, run.err
    assert len(run.err.strip().splitlines()) == 1
    assert "locked by another process" in run.err and "?timeout=SECONDS" in run.err
    with sqlite3.connect(db) as con:
        assert con.execute("SELECT COUNT(*) FROM learning_runs").fetchone()[0] == 1


def test_a_row_no_back_end_could_store_is_refused_before_it_is_written(tmp_path):
    """The limits PostgreSQL keeps hold on SQLite too, checked as a session writes."""
    from tol.core.errors import InputError
    from tol.db.models import Experiment
    from tol.db.session import open_database

    db = open_database(tmp_path / "limits.db")
    for row, needle in ((Experiment(name="x" * 256, config={}), "experiments.name: 256"),
                        (Experiment(name="nan", config={"a": float("nan")}),
                         "experiments.config: holds NaN")):
        with db.session() as s, pytest.raises(InputError, match=needle):
            s.add(row)
            s.commit()
    with db.session() as s:
        assert s.query(Experiment).count() == 0
    db.close()
