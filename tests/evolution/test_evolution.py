"""The generational loop: selection, determinism, resume after kill -9, faults, queries."""

from __future__ import annotations

import csv
import json
import shlex
import shutil
import signal
import sqlite3
import time

import pytest

from tests import faults
from tests.cli import assert_refused, tol
from tests.helpers import TINY, experiment_file, final_population, individuals
from tol.core.settings import override
from tol.db.session import open_database
from tol.evolution.experiment import load_experiment
from tol.evolution.loop import evolve, survivors
from tol.execution.local import ProcessExecutor, SerialExecutor


@pytest.fixture(scope="module")
def serial_run(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("serial")
    db = tmp / "s.db"
    run = tol("evolve", experiment_file(tmp, workers=1), "--db", db, "--json")
    assert run.code == 0, run.err
    return db, run


@pytest.mark.slow
def test_evolve_runs_and_stores_everything(serial_run):
    db, run = serial_run
    summary = run.json()
    assert summary["status"] == "done" and summary["generations_completed"] == 3
    paces = [line for line in run.err.splitlines() if "trials/s, about" in line]
    assert len(paces) == 3 and paces[-1].split("; ")[1].startswith("12/12 newborns")
    # what it will do, said before it starts (the tiny file: 4 seeded with two robots)
    assert run.err.splitlines()[0] == (
        "experiment 1 (tiny): a population of 4 seeded with spider9 and gecko7 and 2 random "
        "bodies, 2 generations after generation 0 with 4 newborns each, every newborn "
        "learning for 10 trials of 2 s with bea")
    assert [g["size"] for g in summary["generations"]] == [4, 4, 4]
    rows = individuals(db)
    assert len(rows) == 12  # 4 initial + 2 generations of 4 newborns
    with sqlite3.connect(db) as con:
        runs = con.execute("SELECT COUNT(*), SUM(evaluations) FROM learning_runs").fetchone()
        trials = con.execute("SELECT COUNT(*) FROM trials").fetchone()[0]
        linked = con.execute("SELECT COUNT(*) FROM learning_runs WHERE individual_id IS NOT"
                             " NULL").fetchone()[0]
        stats = con.execute("SELECT modules, hinges, bricks, limbs FROM individuals WHERE"
                            " key = 'g0-i0'").fetchone()
    assert runs == (12, 120) and trials == 120 and linked == 12
    assert stats == (17, 8, 8, 4)  # spider9
    children = [r for r in rows if r[6] > 0]
    assert all(r[4] is not None for r in children)  # every child has a parent


@pytest.mark.slow
def test_same_seed_same_results_with_one_or_two_workers(serial_run, tmp_path):
    db1, _ = serial_run
    db2 = tmp_path / "p.db"
    assert tol("evolve", experiment_file(tmp_path, workers=2), "--db", db2, "--quiet").code == 0
    assert individuals(db1) == individuals(db2)


@pytest.mark.slow
def test_resume_after_kill_9_ends_like_an_uninterrupted_run(serial_run, tmp_path):
    db_ref, _ = serial_run
    db = tmp_path / "k.db"
    path = experiment_file(tmp_path, workers=1)
    killed = faults.run_killed("evolve", path, "--db", db, "--quiet", after_newborn="g1-i1")
    assert killed == -signal.SIGKILL
    before = individuals(db)
    assert [r[0] for r in before] == ["g0-i0", "g0-i1", "g0-i2", "g0-i3", "g1-i0", "g1-i1"]
    resumed = tol("evolve", path, "--db", db, "--resume", "--quiet")
    assert resumed.code == 0, resumed.err
    after = individuals(db)
    assert [r[0] for r in after] == sorted({r[0] for r in after})  # no key stored twice
    assert after[: len(before)] != [] and len(after) == 12
    ref = individuals(db_ref)
    assert [r[:3] for r in after] == [r[:3] for r in ref]
    assert final_population(db) == final_population(db_ref)


@pytest.mark.slow
def test_sigterm_stops_evolve_as_interrupted_with_its_resume_command(serial_run, tmp_path):
    db = tmp_path / "t.db"
    path = experiment_file(tmp_path, workers=2)
    run = faults.run_signalled("evolve", path, "--db", db, "--quiet", sig=signal.SIGTERM,
                               after_newborn="g1-i0")
    assert run.returncode == 130 and "Traceback" not in run.stderr, run.stderr
    (line,) = [x for x in run.stderr.splitlines() if x.startswith("interrupted")]
    command = shlex.split(line.split("with ", 1)[1])
    assert command == ["tol", "evolve", str(path), "--db", str(db), "--quiet", "--resume"]
    with sqlite3.connect(db) as con:
        assert con.execute("SELECT status FROM experiments").fetchone()[0] == "interrupted"
    assert tol(*command[1:]).code == 0
    assert individuals(db) == individuals(serial_run[0])


@pytest.mark.slow
def test_kill_9_of_evolve_leaves_no_worker_behind(tmp_path):
    db = tmp_path / "orphans.db"
    path = experiment_file(tmp_path, workers=2)
    killed = faults.run_killed("evolve", path, "--db", db, "--quiet", after_newborn="g0-i1")
    assert killed == -signal.SIGKILL

    def alive() -> list[int]:
        return faults.processes_naming(db)

    deadline = time.monotonic() + 10
    while alive() and time.monotonic() < deadline:
        time.sleep(0.2)
    assert alive() == []


@pytest.mark.slow
def test_a_crashed_worker_is_retried_and_a_failing_newborn_marked(tmp_path, monkeypatch):
    monkeypatch.setenv("TOL_TEST_MARKER", str(tmp_path / "marker"))
    exp = override(load_experiment(experiment_file(tmp_path)),
                   {"generations": 1, "db": str(tmp_path / "c.db")})
    db = open_database(exp.database)
    executor = ProcessExecutor(2)
    try:
        evolve(exp, db, executor, log=lambda m: None, learner=faults.crash_once)
    finally:
        executor.close()
    assert (tmp_path / "marker").exists()  # the worker did die once
    born = individuals(tmp_path / "c.db")
    assert born and all(r[8] == "learned" for r in born)
    exp2 = override(exp, {"db": str(tmp_path / "f.db")})
    evolve(exp2, open_database(exp2.database), SerialExecutor(), log=lambda m: None,
           learner=faults.always_fails)
    rows = {r[0]: r for r in individuals(tmp_path / "f.db")}
    assert rows["g1-i1"][8] == "failed" and rows["g1-i1"][1] is None
    assert rows["g1-i1"][7] == 1  # dead at birth, never in a population
    with sqlite3.connect(tmp_path / "f.db") as con:
        failure = con.execute("SELECT failure FROM individuals WHERE key = 'g1-i1'").fetchone()
        status = con.execute("SELECT status FROM experiments").fetchone()
    assert "refused this body" in failure[0] and status[0] == "done"


def test_survivor_selection(tmp_path):
    class Ind:  # what selection reads of a stored individual
        def __init__(self, i, f):
            self.id, self.fitness, self.key, self.born, self.origin = i, f, f"g0-i{i}", 0, "x"
            self.modules = self.hinges = self.bricks = self.limbs = 1
            self.parent1_id = self.parent2_id = None

    pop = [Ind(1, 0.5), Ind(2, 0.9), Ind(3, 0.1)]
    kids = [Ind(4, 0.2), Ind(5, 0.8), Ind(6, None), Ind(7, 0.3)]
    exp = override(load_experiment(experiment_file(tmp_path)),
                   {"population.size": 3, "population.offspring": 4})
    gen, cells = survivors(override(exp, {"selection.elitism": 1}), pop, kids)
    assert cells == {}  # an archive's cells only under MAP-Elites
    assert [p.id for p in gen] == [2, 5, 7]  # the elite, then the best children
    steady, _ = survivors(override(exp, {"selection.survivors": "steady-state"}), pop, kids)
    assert [p.id for p in steady] == [2, 5, 1]  # the best of parents and children


@pytest.mark.slow
def test_db_summary_lineage_and_best(serial_run, tmp_path):
    db, _ = serial_run
    s = tol("db", "summary", db, "--json").json()
    assert [g["generation"] for g in s["generations"]] == [0, 1, 2]
    for g in s["generations"]:
        assert {"size", "best", "mean", "median", "diversity", "distinct_bodies"} <= g.keys()
        assert g["best"] >= g["median"]
    text = tol("db", "summary", db).out
    assert "generation" in text and "diversity" in text
    lineage = tol("db", "lineage", db, "g2-i0", "--json").json()

    def depth(n):
        return 1 + max((depth(p) for p in n["parents"]), default=0)

    def generations(n):
        return {n["generation"]} | set().union(*(generations(p) for p in n["parents"]))

    assert depth(lineage) >= 2 and 0 in generations(lineage)
    picture = tmp_path / "lineage.png"
    drawn = tol("db", "lineage", db, "g2-i0", "--plot", picture)
    assert "g2-i0" in drawn.out and picture.stat().st_size > 10_000
    out = tmp_path / "best"
    best = tol("db", "best", db, "-n", "2", "--export", out, "--json").json()
    assert len(best) == 2 and best[0]["fitness"] >= best[1]["fitness"]
    # the printed command replays the learned fitness: its replay file carries the settings
    command = shlex.split(best[0]["simulate"])
    assert command == ["tol", "simulate", best[0]["weights_file"]]
    replay = tol(*command[1:], "--json").json()
    assert replay["fitness"] == replay["stored_fitness"] == best[0]["fitness"]
    assert_refused(tol("db", "lineage", db, "g9-i9"), "no individual")
    assert_refused(tol("db", "summary", tmp_path / "none.db"), "does not exist")


def test_best_export_stays_in_its_folder_and_is_whole_or_absent(serial_run, tmp_path):
    db = tmp_path / "keys.db"
    shutil.copy(serial_run[0], db)
    with sqlite3.connect(db) as con:  # a hostile key on the best individual
        (best_id,) = con.execute("SELECT id FROM individuals WHERE fitness IS NOT NULL "
                                 "ORDER BY fitness DESC, id LIMIT 1").fetchone()
        con.execute("UPDATE individuals SET key = '../../escaped' WHERE id = ?", (best_id,))
    out = tmp_path / "a" / "out"
    run = tol("db", "best", db, "-n", "2", "--export", out, "--json")
    assert run.code == 0, run.err
    written = sorted(p.relative_to(tmp_path) for p in tmp_path.rglob("*") if p.is_file()
                     and ".db" not in p.name)
    assert all(p.parts[:2] == ("a", "out") for p in written) and len(written) == 5, written
    assert (out / ".tol-made").read_text().split()[1::2] == sorted(
        p.name for p in out.iterdir() if p.name != ".tol-made")  # what tol wrote there
    assert shlex.split(run.json()[0]["render"])[-1] == "_.._escaped.webm"
    with sqlite3.connect(db) as con:  # the second best's genome is broken: nothing appears
        con.execute("UPDATE genomes SET graph = '{\"nodes\": 3}' WHERE id = (SELECT genome_id "
                    "FROM individuals WHERE fitness IS NOT NULL ORDER BY fitness DESC, id "
                    "LIMIT 1 OFFSET 1)")
    broken = tmp_path / "broken"
    failed = tol("db", "best", db, "-n", "2", "--export", broken)
    assert failed.code == 2 and not broken.exists()
    assert not list(tmp_path.glob(".broken*"))


@pytest.mark.parametrize("fmt", ["csv", "parquet"])
def test_db_export_writes_every_table(serial_run, tmp_path, fmt):
    db, _ = serial_run
    out = tmp_path / "tables"
    counts = tol("db", "export", db, "--format", fmt, "-o", out, "--json").json()
    with sqlite3.connect(db) as con:
        names = {n for (n,) in con.execute("SELECT name FROM sqlite_master WHERE type='table'")}
        expected = {n: con.execute(f"SELECT COUNT(*) FROM {n}").fetchone()[0] for n in names}
    assert counts == expected and counts["trials"] > 0
    assert sorted(p.name for p in out.iterdir()) == sorted([*(f"{n}.{fmt}" for n in names),
                                                            ".tol-made"])
    if fmt == "csv":
        with open(out / "individuals.csv") as f:
            rows = list(csv.DictReader(f))
        assert len(rows) == counts["individuals"] and {"key", "fitness", "born"} <= rows[0].keys()
        with open(out / "trials.csv") as f:
            params = json.loads(next(csv.DictReader(f))["params"])
        assert isinstance(params, list) and all(0 <= p <= 1 for p in params)
    else:
        import pyarrow.parquet as pq

        trials = pq.read_table(out / "trials.parquet")
        assert trials.num_rows == counts["trials"]
        params = trials.schema.field("params").type
        assert params.num_fields == 1 and str(params.value_type) == "double"
        config = pq.read_table(out / "learning_runs.parquet").column("config")[0].as_py()
        assert json.loads(config)["learning"]["budget"] > 0
    assert_refused(tol("db", "export", db, "--format", "xlsx", "-o", out), "invalid choice")


@pytest.mark.slow
def test_lineage_of_any_depth_and_with_a_missing_parent(serial_run, tmp_path):
    db = tmp_path / "deep.db"
    shutil.copy(serial_run[0], db)
    with sqlite3.connect(db) as con:  # a chain of 1500 births above g2-i0, its top missing
        cols = [r[1] for r in con.execute("PRAGMA table_info(individuals)")]
        row = dict(zip(cols, con.execute("SELECT * FROM individuals WHERE key = 'g2-i0'")
                       .fetchone(), strict=True))
        parent = 10**6  # not in the database
        for i in range(1500):
            row.update(id=None, key=f"deep-{i}", parent1_id=parent, parent2_id=None, born=3 + i)
            parent = con.execute(f"INSERT INTO individuals ({', '.join(cols)}) VALUES "
                                 f"({', '.join('?' * len(cols))})", list(row.values())).lastrowid
    text = tol("db", "lineage", db, "deep-1499")
    assert text.code == 0, text.err
    lines = text.out.splitlines()
    assert len(lines) == 1501 and "(not in the database)" in lines[-1]
    picture = tmp_path / "short.png"
    short = tol("db", "lineage", db, "deep-2", "--plot", picture, "--json")
    assert short.code == 0, short.err
    assert short.json()["parents"][0]["parents"][0]["parents"][0]["missing"] is True
    assert picture.stat().st_size > 5_000


@pytest.mark.parametrize(("extra", "needle"), [
    ("colour = 3\n", "colour"),
    ("[selection]\nsurvivors = 'lottery'\n", "selection.survivors"),
    ("[learning.x]\ny = 1\n", "learning.x"),
])
def test_malformed_experiments_are_refused_before_anything_is_written(tmp_path, extra, needle):
    db = tmp_path / "m.db"
    assert_refused(tol("evolve", experiment_file(tmp_path, extra=extra), "--db", db), needle)
    assert not db.exists()


@pytest.mark.parametrize(("old", "new", "needle"), [
    ("size = 4", "size = 0", "population.size"),
    ("size = 4", 'size = "four"', "population.size"),
    ('"gecko7"]', '"dodo"]', "dodo"),
    ("budget = 10", "budget = -1", "budget"),
])
def test_bad_values_name_their_key(tmp_path, old, new, needle):
    path = tmp_path / "bad.toml"
    path.write_text(TINY.replace(old, new))
    db = tmp_path / "m.db"
    assert_refused(tol("evolve", path, "--db", db), needle)
    assert not db.exists()


def test_resume_with_other_workers_is_fine_but_not_other_settings(serial_run, tmp_path):
    db, _ = serial_run
    done = tol("evolve", experiment_file(tmp_path, workers=2), "--db", db, "--resume",
               "--quiet")
    assert done.code == 0, done.err  # nothing left to do, and the worker count is free
    assert_refused(tol("evolve", experiment_file(tmp_path), "--db", tmp_path / "new.db",
                       "--resume"), "does not exist")
    assert not (tmp_path / "new.db").exists()
    assert_refused(tol("evolve", experiment_file(tmp_path), "--db", db, "--seed", "-1"), "seed")


def test_identical_bodies_share_one_genome_row(serial_run):
    db, _ = serial_run
    with sqlite3.connect(db) as con:
        n_rows = con.execute("SELECT COUNT(*) FROM genomes").fetchone()[0]
        distinct = con.execute("SELECT COUNT(DISTINCT genome_id) FROM individuals").fetchone()[0]
        graphs = [json.loads(g)["modules"] for (g,) in con.execute("SELECT graph FROM genomes")]
    assert n_rows == distinct
    assert len({json.dumps(g) for g in graphs}) == n_rows  # no two rows hold the same body


def test_resume_refuses_other_settings(serial_run, tmp_path):
    db, _ = serial_run
    before = individuals(db)
    run = tol("evolve", experiment_file(tmp_path), "--db", db, "--resume", "--budget", "11")
    assert_refused(run, "other settings", "budget")
    assert individuals(db) == before
    json.dumps(before)
