"""Learning runs in SQLite: every trial stored, resume after kill -9, refusals."""

from __future__ import annotations

import json
import shlex
import signal
import sqlite3
from pathlib import Path

import pytest

from tests import faults
from tests.cli import assert_refused, tol, tol_started
from tests.helpers import genome_added_twice
from tol.db.migrations import SCHEMA_VERSION
from tol.learn.base import LEARNERS

SMALL = ["--budget", "40", "--switch-after", "20", "--duration", "3", "--quiet"]


def trials(db: Path, run_id: int = 1) -> list[tuple]:
    with sqlite3.connect(db) as con:
        return con.execute('SELECT "index", phase, params, fitness, displacement, sim_seconds,'
                           " wall_sim_seconds, wall_learner_seconds, failure FROM trials"
                           " WHERE run_id = ? ORDER BY \"index\"", (run_id,)).fetchall()


@pytest.mark.slow
def test_every_trial_is_stored_with_its_parts(tmp_path):
    db = tmp_path / "l.db"
    run = tol("learn", "gecko7", "--db", db, "--seed", "3", "--json", *SMALL)
    assert run.code == 0, run.err
    out = run.json()
    for key in ("run_id", "best_fitness", "best_weights", "evaluations", "wall_seconds",
                "learner_seconds", "simulation_seconds", "record"):
        assert key in out
    assert out["evaluations"] == 40 and out["record"] == {"switch_at": 20}
    rows = trials(db)
    assert [r[0] for r in rows] == list(range(40))
    assert [r[1] for r in rows] == ["BO"] * 20 + ["EA"] * 20
    assert all(len(eval(r[2])) == 13 for r in rows)
    assert max(r[3] for r in rows) == out["best_fitness"]
    assert all(r[5] == 3.0 and r[6] > 0 for r in rows)
    with sqlite3.connect(db) as con:
        assert con.execute("PRAGMA journal_mode").fetchone()[0] == "wal"
        status, learner, seed, cfg = con.execute(
            "SELECT status, learner, seed, config FROM learning_runs").fetchone()
    assert (status, learner, seed) == ("done", "bea", 3) and '"switch_after": 20' in cfg
    with sqlite3.connect(db) as con:
        parts, sources, versions = con.execute(
            "SELECT t.parts, r.sources, r.versions FROM trials t JOIN learning_runs r "
            "ON r.id = t.run_id WHERE t.\"index\" = 0").fetchone()
    assert set(json.loads(parts)) == {"delta", "e1", "e2", "e3"}  # the directed task's own
    assert json.loads(sources) == {"learner": {"name": "bea"}, "brain": {"name": "cpg"},
                                   "task": {"name": "directed"}, "terrain": {"name": "flat"}}
    assert json.loads(versions)["mujoco"] == __import__("mujoco").__version__


@pytest.mark.slow
def test_kill_mid_run_then_resume_loses_and_repeats_nothing(tmp_path):
    db = tmp_path / "k.db"
    args = ["learn", "babyA", "--db", str(db), "--seed", "7", "--budget", "60",
            "--switch-after", "25", "--duration", "3", "--quiet", "--workers", "1"]
    # killed right after the first EA generation (trials 25-33) is committed
    assert faults.run_killed(*args, after_trials=34) == -signal.SIGKILL
    assert len(trials(db)) == 34
    resumed = tol("learn", "--resume", "1", "--db", db, "--json", "--quiet")
    assert resumed.code == 0, resumed.err
    rows = trials(db)
    assert [r[0] for r in rows] == list(range(60))  # nothing lost, nothing twice
    # and exactly what an uninterrupted run with the same seed does
    clean = tmp_path / "c.db"
    assert tol(*[str(a) if a != str(db) else str(clean) for a in args]).code == 0
    assert [r[2] for r in trials(clean)] == [r[2] for r in rows]
    assert resumed.json()["best_fitness"] == max(r[3] for r in rows)


@pytest.mark.slow
def test_sigterm_interrupts_like_ctrl_c_and_prints_the_whole_resume_command(tmp_path):
    db = tmp_path / "my db.db"  # a space: the printed command must quote it
    run = faults.run_signalled("learn", "gecko7", "--db", db, "--seed", "2", "--budget", "40",
                               "--duration", "2", "--quiet", "--workers", "1",
                               sig=signal.SIGTERM, after_trials=12)
    assert run.returncode == 130, run.stderr
    (line,) = [x for x in run.stderr.splitlines() if x.startswith("interrupted")]
    assert "Traceback" not in run.stderr
    command = shlex.split(line.split("with ", 1)[1])
    assert command == ["tol", "learn", "--resume", "1", "--db", str(db)]
    with sqlite3.connect(db) as con:
        assert con.execute("SELECT status FROM learning_runs").fetchone()[0] == "interrupted"
    resumed = tol(*command[1:], "--quiet")
    assert resumed.code == 0, resumed.err
    assert len(trials(db)) == 40


@pytest.mark.slow
def test_other_programs_databases_and_newer_schemas_are_refused_untouched(tmp_path):
    other = tmp_path / "other.db"
    with sqlite3.connect(other) as con:
        con.execute("CREATE TABLE customers (id INTEGER PRIMARY KEY, name TEXT)")
        con.execute("INSERT INTO customers (name) VALUES ('Ada')")
    before = other.read_bytes()
    assert_refused(tol("learn", "gecko7", "--db", other, *SMALL), "another program's tables",
                   "customers")
    assert_refused(tol("db", "summary", other), "another program's tables")
    assert other.read_bytes() == before and not list(tmp_path.glob("other.db-*"))
    junk = tmp_path / "junk.db"
    junk.write_bytes(b"not a database at all" * 100)
    assert_refused(tol("learn", "gecko7", "--db", junk, *SMALL), "not an SQLite database")
    assert junk.read_bytes() == b"not a database at all" * 100
    newer = tmp_path / "newer.db"
    assert tol("learn", "gecko7", "--db", newer, *SMALL).code == 0
    with sqlite3.connect(newer) as con:
        con.execute("UPDATE meta SET value = '99' WHERE key = 'schema_version'")
    assert_refused(tol("db", "summary", newer), "schema version 99",
                   f"this tol's {SCHEMA_VERSION}")
    assert_refused(tol("learn", "gecko7", "--db", newer, *SMALL), "schema version 99")


@pytest.mark.slow
def test_processes_opening_one_new_database_at_once_all_succeed(tmp_path):
    db = tmp_path / "new.db"
    procs = [tol_started("learn", robot, "--db", db, "--budget", "2", "--duration", "0.5",
                         "--quiet", pipes=True)
             for robot in ("spider9", "gecko7", "babyA", "gecko7")]
    errors = [p.communicate(timeout=120)[1] for p in procs]
    assert [p.returncode for p in procs] == [0, 0, 0, 0], errors
    with sqlite3.connect(db) as con:
        assert con.execute("SELECT COUNT(*) FROM learning_runs").fetchone()[0] == 4
        assert con.execute("PRAGMA journal_mode").fetchone()[0] == "wal"


@pytest.mark.slow
def test_a_run_stored_by_an_older_tol_resumes_as_it_ran(tmp_path):
    db = tmp_path / "old.db"
    args = ["learn", "gecko7", "--db", str(db), "--seed", "4", "--budget", "50",
            "--switch-after", "20", "--duration", "2", "--quiet", "--workers", "1",
            "--set", "learning.ea.survivors=comma"]
    assert faults.run_killed(*args, after_trials=30) == -signal.SIGKILL
    with sqlite3.connect(db) as con:  # rewrite its configuration in the old flat layout
        cfg = json.loads(con.execute("SELECT config FROM learning_runs").fetchone()[0])
        lrn = cfg["learning"]
        ea = {k: v for k, v in lrn["ea"].items() if k != "survivors"}  # before the setting
        bo = dict(lrn["bo"], n_init=lrn["bo"]["initial_samples"], kappa=None)
        del bo["initial_samples"]
        old = {"algorithm": lrn["learner"], "budget": lrn["budget"], "seed": cfg["seed"],
               "trial": dict(lrn["trial"], gamma_deg=cfg["world"]["target_angle"]),
               "bea": dict(lrn["bea"], bo=bo, ea=ea)}
        con.execute("UPDATE learning_runs SET config = ?", (json.dumps(old),))
    resumed = tol("learn", "--resume", "1", "--db", db, "--quiet")
    assert resumed.code == 0, resumed.err
    clean = tmp_path / "clean.db"
    assert tol(*[str(clean) if a == str(db) else a for a in args]).code == 0
    assert [r[2] for r in trials(db)] == [r[2] for r in trials(clean)]


@pytest.mark.slow
def test_bad_input_leaves_the_database_untouched(tmp_path):
    (tmp_path / "file").write_text("")
    db = tmp_path / "u.db"
    assert tol("learn", "gecko7", "--db", db, *SMALL).code == 0
    before = db.read_bytes()
    assert_refused(tol("learn", "gecko7", "--db", db, "--budget", "0"), "budget")
    assert_refused(tol("learn", "gecko7", "--db", db, "--learner", "sgd"), "unknown learner",
                   ", ".join(LEARNERS.names()))
    assert_refused(tol("learn", "--resume", "99", "--db", db), "no learning run 99")
    assert_refused(tol("learn", "gecko7", "--db", db, "--duration", "-1"), "duration")
    assert_refused(tol("learn", "gecko7", "--db", db, "--seed", "-3"), "seed")
    assert_refused(tol("learn", "gecko7", "--db", db, "--target-angle", "nan"), "--target-angle")
    assert_refused(tol("learn", "gecko7", "--db", db, "-o", tmp_path / "file" / "w.json"),
                   "cannot write")
    assert db.read_bytes() == before
    assert_refused(tol("learn", "--resume", "1", "--db", tmp_path / "none.db"), "does not exist")
    assert not (tmp_path / "none.db").exists()
    blocked = tmp_path / "file"
    assert_refused(tol("learn", "gecko7", "--db", blocked / "x.db", *SMALL), "database")


@pytest.mark.slow
def test_resuming_a_finished_run_changes_nothing(tmp_path):
    db = tmp_path / "f.db"
    first = tol("learn", "gecko7", "--db", db, "--json", *SMALL).json()
    again = tol("learn", "--resume", "1", "--db", db, "--json", "--quiet").json()
    assert again["best_fitness"] == first["best_fitness"] and len(trials(db)) == 40


@pytest.mark.slow
def test_weights_file_from_learn_replays_with_simulate(tmp_path):
    db, w = tmp_path / "w.db", tmp_path / "best.json"
    out = tol("learn", "gecko7", "--db", db, "--json", "-o", w, *SMALL).json()
    sim = tol("simulate", "gecko7", "--weights", w, "--duration", "3", "--json").json()
    assert sim["fitness"] == out["best_fitness"]





def test_a_genome_two_processes_add_at_once_is_one_row_on_sqlite(tmp_path):
    assert genome_added_twice(tmp_path / "g.db") == (1, 1, 1)
