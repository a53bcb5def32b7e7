"""The same models on PostgreSQL, through the database URL (when a server is at hand:
``.ci/run`` starts the machine's PostgreSQL and sets TOL_TEST_POSTGRES_URL)."""

from __future__ import annotations

import os
import sqlite3

import pytest

from tests.cli import empty_postgres, one_generation, tol

URL = os.environ.get("TOL_TEST_POSTGRES_URL")
pytestmark = pytest.mark.skipif(not URL, reason="no PostgreSQL server (TOL_TEST_POSTGRES_URL)")



@pytest.fixture()
def pg():
    return empty_postgres(URL)


@pytest.mark.slow
def test_learn_and_evolve_on_postgres_match_sqlite(pg, tmp_path):
    args = ["gecko7", "--budget", "8", "--switch-after", "5", "--duration", "2", "--quiet",
            "--json", "--seed", "9"]
    on_pg = tol("learn", *args, "--db", pg)
    on_sqlite = tol("learn", *args, "--db", tmp_path / "l.db")
    assert on_pg.code == 0, on_pg.err
    assert on_pg.json()["best_fitness"] == on_sqlite.json()["best_fitness"]
    exp = tmp_path / "pg.toml"
    exp.write_text(one_generation("pg", seed=4))
    assert tol("evolve", exp, "--db", pg, "--quiet").code == 0, "evolve on PostgreSQL"
    assert tol("evolve", exp, "--db", tmp_path / "e.db", "--quiet").code == 0
    pg_summary = tol("db", "summary", pg, "--json").json()["generations"]
    lite_summary = tol("db", "summary", tmp_path / "e.db", "--json").json()["generations"]
    assert pg_summary == lite_summary
    assert "g1-i0" in tol("db", "lineage", pg, "g1-i0").out
    with sqlite3.connect(tmp_path / "e.db") as con:
        assert con.execute("SELECT COUNT(*) FROM individuals").fetchone()[0] == 6


def test_a_genome_two_processes_add_at_once_is_one_row_on_postgres(pg):
    from tests.test_learn_storage import genome_added_twice

    a, b, rows = genome_added_twice(pg)
    assert a == b and rows == 1
