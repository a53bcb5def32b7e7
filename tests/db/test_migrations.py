"""Schema versions: an older database is refused until `tol db upgrade` migrates it, and
the migrated schema is the one a new database gets."""

from __future__ import annotations

import json
import shutil
import sqlite3

import pytest
from sqlalchemy import create_engine, inspect, text

from tests.cli import ROOT, assert_refused, tol
from tol.db.migrations import SCHEMA_VERSION
from tol.db.session import open_database

SCHEMA1 = ROOT / "tests" / "data" / "schema1.db"  # written by tol 0.1.0 before migrations
SCHEMA1_EXPERIMENT = ROOT / "tests" / "data" / "schema1.toml"  # the file it was run with


def columns(url: str) -> dict[str, set[str]]:
    engine = create_engine(url)
    try:
        found = inspect(engine)
        return {t: {c["name"] for c in found.get_columns(t)} for t in found.get_table_names()}
    finally:
        engine.dispose()


def nullable(url: str) -> dict[tuple[str, str], bool]:
    engine = create_engine(url)
    try:
        found = inspect(engine)
        return {(t, c["name"]): c["nullable"] for t in found.get_table_names()
                for c in found.get_columns(t)}
    finally:
        engine.dispose()


@pytest.mark.slow
def test_an_older_database_is_refused_untouched_then_upgraded(tmp_path):
    db = tmp_path / "old.db"
    shutil.copy(SCHEMA1, db)
    with sqlite3.connect(db) as con:  # a failed trial, stored as -1.0 then
        (failed,) = con.execute('SELECT MIN(id) FROM trials').fetchone()
        con.execute("UPDATE trials SET fitness = -1.0, failure = 'diverged' WHERE id = ?",
                    (failed,))
    before = db.read_bytes()
    with sqlite3.connect(db) as con:  # what version 4 moves out of generic columns
        old_parts = con.execute('SELECT id, delta, e1, e2, e3 FROM trials').fetchall()
        old_switch = con.execute("SELECT id, switch_at FROM learning_runs").fetchall()
        old_runs = con.execute("SELECT id, algorithm, optimizer_seconds, config "
                               "FROM learning_runs").fetchall()
        old_experiment = json.loads(con.execute("SELECT config FROM experiments").fetchone()[0])
    run = tol("db", "summary", db)
    assert_refused(run, "schema version 1", f"tol db upgrade {db}")
    assert db.read_bytes() == before
    up = tol("db", "upgrade", db)
    assert up.code == 0, up.err
    assert up.out.strip() == f"{db}: schema version 1 -> {SCHEMA_VERSION}"
    assert tol("db", "upgrade", db).out.strip().endswith("up to date")
    with sqlite3.connect(db) as con:
        parts = {i: json.loads(p) for i, p in con.execute("SELECT id, parts FROM trials")}
        records = dict(con.execute("SELECT id, record FROM learning_runs"))
        sources = {json.loads(s)["task"]["name"]
                   for (s,) in con.execute("SELECT sources FROM learning_runs")}
        without = con.execute("SELECT id FROM trials WHERE fitness IS NULL").fetchall()
    assert without == [(failed,)]  # version 6: a failed trial has no fitness
    assert all(parts[i] == {"delta": d, "e1": a, "e2": b, "e3": c}
               for i, d, a, b, c in old_parts)
    assert all((json.loads(records[i]) if records[i] else None) ==
               ({"switch_at": n} if n is not None else None) for i, n in old_switch)
    assert sources == {"directed"}
    with sqlite3.connect(db) as con:  # version 9: one name for the learner
        runs = {i: (name, seconds, json.loads(c)) for i, name, seconds, c in con.execute(
            "SELECT id, learner, learner_seconds, config FROM learning_runs")}
        experiment = json.loads(con.execute("SELECT config FROM experiments").fetchone()[0])
    assert old_runs and all(runs[i][:2] == (name, seconds) for i, name, seconds, _ in old_runs)
    for i, _, _, c in old_runs:  # the key renamed in place; every other value as it was
        was = json.loads(c)
        was["learning"] = {("learner" if k == "algorithm" else k): v
                           for k, v in was["learning"].items()}
        assert runs[i][2] == was and list(runs[i][2]["learning"]) == list(was["learning"])
    assert experiment["learning"]["learner"] == old_experiment["learning"]["algorithm"]
    assert "algorithm" not in experiment["learning"]
    fresh = tmp_path / "new.db"
    open_database(str(fresh)).engine.dispose()
    assert columns(f"sqlite:///{db}") == columns(f"sqlite:///{fresh}")
    assert nullable(f"sqlite:///{db}") == nullable(f"sqlite:///{fresh}")
    summary = tol("db", "summary", db, "--json")
    assert summary.code == 0, summary.err
    assert [g["size"] for g in summary.json()["generations"]] == [2, 2]
    assert tol("db", "lineage", db, "g1-i0").code == 0
    best = tol("db", "best", db, "--export", tmp_path / "best", "--json")
    assert best.code == 0, best.err
    # its stored settings predate selection.mode; the finished experiment still resumes
    with sqlite3.connect(db) as con:
        stored = json.loads(con.execute("SELECT config FROM experiments").fetchone()[0])
    assert "mode" not in stored["selection"]
    again = tol("evolve", SCHEMA1_EXPERIMENT, "--db", db, "--resume", "--quiet")
    assert again.code == 0, again.err
    assert_refused(tol("evolve", SCHEMA1_EXPERIMENT, "--db", db, "--resume", "--mode",
                       "asynchronous"), "selection.mode")


def test_postgres_version_1_gets_64_bit_seeds_and_the_new_columns(postgres):
    learned = tol("learn", "gecko7", "--budget", "2", "--duration", "0.2", "--db", postgres,
                  "--quiet")
    assert learned.code == 0, learned.err
    engine = create_engine(postgres)
    with engine.begin() as con:  # as tol 0.1.0 made it: 32-bit seeds, version 1
        con.execute(text("UPDATE learning_runs SET config = CAST(REPLACE(CAST(config AS TEXT), "
                         "'\"learner\":', '\"algorithm\":') AS JSON)"))
        for table in ("experiments", "learning_runs"):
            con.execute(text(f"ALTER TABLE {table} ALTER COLUMN seed TYPE integer"))
        for table, column in (("individuals", "initial"), ("individuals", "arrival"),
                              ("experiments", "lease"), ("experiments", "heartbeat"),
                              ("learning_runs", "lease"), ("learning_runs", "heartbeat")):
            con.execute(text(f"ALTER TABLE {table} DROP COLUMN {column}"))
        for table, new, old in (("learning_runs", "learner", "algorithm"),
                                ("learning_runs", "learner_seconds", "optimizer_seconds"),
                                ("trials", "wall_learner_seconds", "wall_optimizer_seconds")):
            con.execute(text(f"ALTER TABLE {table} RENAME COLUMN {new} TO {old}"))
        con.execute(text("UPDATE meta SET value = '1' WHERE key = 'schema_version'"))
        stored = con.execute(text("SELECT config FROM learning_runs")).scalar_one()
    engine.dispose()
    assert stored["learning"]["algorithm"] == "bea"  # as an older tol stored it
    assert_refused(tol("db", "summary", postgres), "schema version 1", "tol db upgrade")
    up = tol("db", "upgrade", postgres)
    assert up.code == 0, up.err
    engine = create_engine(postgres)
    try:
        seed = {c["name"]: c for c in inspect(engine).get_columns("experiments")}["seed"]
        assert str(seed["type"]) == "BIGINT"
        assert {"initial", "arrival"} <= {c["name"] for c in
                                          inspect(engine).get_columns("individuals")}
        assert {"learner", "learner_seconds"} <= {c["name"] for c in
                                                  inspect(engine).get_columns("learning_runs")}
        with engine.connect() as con:
            name, config = con.execute(text("SELECT learner, config FROM learning_runs")).one()
        assert name == config["learning"]["learner"] == "bea"
        assert "algorithm" not in config["learning"]
    finally:
        engine.dispose()
    open_database(postgres, create=False).engine.dispose()
