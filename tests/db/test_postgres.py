"""The same models on PostgreSQL, through the database URL (when a server is at hand:
``.ci/run`` starts the machine's PostgreSQL and sets TOL_TEST_POSTGRES_URL)."""

from __future__ import annotations

import json
import sqlite3

import pytest

from tests.cli import one_generation, tol


@pytest.mark.slow
def test_learn_and_evolve_on_postgres_match_sqlite(postgres, tmp_path):
    args = ["gecko7", "--budget", "8", "--switch-after", "5", "--duration", "2", "--quiet",
            "--json", "--seed", "9"]
    on_pg = tol("learn", *args, "--db", postgres)
    on_sqlite = tol("learn", *args, "--db", tmp_path / "l.db")
    assert on_pg.code == 0, on_pg.err
    assert on_pg.json()["best_fitness"] == on_sqlite.json()["best_fitness"]
    exp = tmp_path / "postgres.toml"
    exp.write_text(one_generation("postgres", seed=4))
    assert tol("evolve", exp, "--db", postgres, "--quiet").code == 0, "evolve on PostgreSQL"
    assert tol("evolve", exp, "--db", tmp_path / "e.db", "--quiet").code == 0
    pg_summary = tol("db", "summary", postgres, "--json").json()["generations"]
    lite_summary = tol("db", "summary", tmp_path / "e.db", "--json").json()["generations"]
    assert pg_summary == lite_summary
    assert "g1-i0" in tol("db", "lineage", postgres, "g1-i0").out
    with sqlite3.connect(tmp_path / "e.db") as con:
        assert con.execute("SELECT COUNT(*) FROM individuals").fetchone()[0] == 6


def test_a_genome_two_processes_add_at_once_is_one_row_on_postgres(postgres):
    from tests.helpers import genome_added_twice

    a, b, rows = genome_added_twice(postgres)
    assert a == b and rows == 1


@pytest.mark.parametrize("backend", ["sqlite", "postgresql"])
def test_what_postgres_cannot_store_is_refused_alike_on_both_before_storing(postgres, tmp_path,
                                                                            backend):
    """A 300-character name and NaN in a stored record: one line on either back end (SQLite
    would keep both; PostgreSQL used to refuse them with a traceback). The name is
    refused where the genome is read, before a database is opened."""
    from tol.genome.io import genome_to_dict, load_genome

    db = postgres if backend == "postgresql" else tmp_path / "n.db"
    doc = genome_to_dict(load_genome("gecko7"))
    doc["name"] = "x" * 300
    (tmp_path / "long.json").write_text(json.dumps(doc))
    long = tol("learn", tmp_path / "long.json", "--budget", "2", "--duration", "1", "--db", db,
               "--quiet")
    assert long.code == 2 and "300 characters" in long.err and "more than the 255" in long.err
    (tmp_path / "nan_search.py").write_text(
        "class Search:\n    def __init__(self, dim, seed): self.dim = dim\n"
        "    def ask(self): return [[0.5] * self.dim]\n"
        "    def tell(self, x, y, sim_seconds=None): pass\n"
        "    def best(self): return [0.5] * self.dim, 0.0\n"
        "    def record(self): return {'spread': float('nan')}\n")
    nan = tol("learn", "gecko7", "--learner", "nan_search:Search", "--budget", "2",
              "--duration", "1", "--db", db, "--quiet", cwd=tmp_path)
    assert nan.code == 2 and "record() returned what cannot be stored as JSON" in nan.err, \
        nan.err
    assert len(nan.err.strip().splitlines()) == 1 and "Traceback" not in long.err + nan.err
