"""Robustness, second pass: the classes of issue 19, each with the examples that broke it.

Real components throughout: special files made with mkfifo and mknod in the test's own
folder (never the system's), real SQLite files damaged byte by byte, real PostgreSQL,
real signals to real processes, real tmpfs mounts for a full disk. The CLI runs in this
process (``tol``), in a process of its own only where the process boundary is the point
(locales, MUJOCO_GL, signals).
"""

from __future__ import annotations

import contextlib
import json
import os
import shlex
import shutil
import signal
import socket
import sqlite3
import stat
import subprocess
import sys
import tempfile
from collections.abc import Iterator
from pathlib import Path

import pytest

from tests import faults
from tests.cli import ROOT, assert_refused, empty_postgres, one_generation, tol, tol_process
from tests.helpers import numeric_keys, renamed_hinge
from tol.core.shipped import GENOMES

NOBODY = 65534


def listing(folder: Path) -> dict[str, tuple[int, int, int]]:
    """Every entry under ``folder``: its kind, device number and size (a FIFO or a device
    node replaced by a regular file shows here)."""
    out = {}
    for p in sorted(folder.rglob("*")):
        info = p.lstat()
        out[str(p.relative_to(folder))] = (stat.S_IFMT(info.st_mode), info.st_rdev,
                                           info.st_size if stat.S_ISREG(info.st_mode) else 0)
    return out


@pytest.fixture(scope="module")
def evolved(tmp_path_factory) -> Path:
    """A small finished experiment's database (two generations of three)."""
    tmp = tmp_path_factory.mktemp("evolved")
    exp = tmp / "small.toml"
    exp.write_text(one_generation("small", seed=3))
    run = tol("evolve", exp, "--db", tmp / "small.db", "--quiet")
    assert run.code == 0, run.err
    with sqlite3.connect(tmp / "small.db") as con:  # all of it in the file: copies are whole
        con.execute("PRAGMA wal_checkpoint(TRUNCATE)")
    return tmp / "small.db"


def fresh_copy(db: Path, folder: Path, name: str = "copy.db") -> Path:
    folder.mkdir(parents=True, exist_ok=True)
    shutil.copy(db, folder / name)
    return folder / name


# -- 1. outputs: nothing but a new path or a regular file is ever replaced ----------------

def special_files(folder: Path, name: str) -> list[Path]:
    """``name`` as each kind of file tol must not replace: a character device (the same
    device as /dev/null, made here), a FIFO, a socket and a symbolic link."""
    kinds = []
    for kind in ("device", "fifo", "socket", "link"):
        path = folder / kind / name
        path.parent.mkdir(parents=True, exist_ok=True)
        if kind == "device":
            os.mknod(path, stat.S_IFCHR | 0o666, os.makedev(1, 3))
        elif kind == "fifo":
            os.mkfifo(path)
        elif kind == "socket":
            sock = socket.socket(socket.AF_UNIX)
            sock.bind(str(path))
            sock.close()
        else:
            (folder / kind / "target").write_text("not tol's")
            path.symlink_to(folder / kind / "target")
        kinds.append(path)
    return kinds


def writers(out: Path, evolved: Path, db: Path) -> list[list[object]]:
    """Every command that writes a file or a folder, with ``out`` as what it writes."""
    genome = GENOMES / "gecko7.json"
    return [
        ["learn", "gecko7", "--budget", "1", "--duration", "0.1", "--db", db, "-o",
         out.with_suffix(".json"), "--quiet"],
        ["body", "export", genome, "--mjcf", out.with_suffix(".xml")],
        ["body", "import-revolve", ROOT / "tests/data/revolve/gecko7.yaml", "-o",
         out.with_suffix(".json")],
        ["body", "picture", genome, "-o", out.with_suffix(".png")],
        ["render", genome, "--duration", "0.1", "-o", out.with_suffix(".webm")],
        ["db", "lineage", evolved, "g1-i0", "--plot", out.with_suffix(".png")],
        ["scenario", "fixed", "--robot", "gecko7", "--weights", "gecko7", "--reps", "1",
         "--duration", "0.1", "--sensing", "none", "--db", db, "--plot", out.with_suffix(".png")],
        ["vision", "train", "--n", "1", "-o", out.with_suffix(".npz")],
        ["db", "export", evolved, "-o", out],
        ["db", "best", evolved, "--export", out],
        ["report", evolved, "-o", out],
    ]


@faults.AS_ROOT
@pytest.mark.slow
def test_special_files_named_as_outputs_are_refused_before_any_work(tmp_path, evolved):
    db = tmp_path / "never.db"
    for out in (tmp_path / "out",):
        for suffix in ("", ".json", ".xml", ".png", ".webm", ".npz"):
            special_files(tmp_path, out.with_suffix(suffix).name)
    before = listing(tmp_path)
    for kind in ("device", "fifo", "socket", "link"):
        for args in writers(tmp_path / kind / "out", evolved, db):
            run = tol(*args)
            assert run.code == 2 and "Traceback" not in run.err, (args, run.err)
            assert len(run.err.strip().splitlines()) == 1, run.err
            assert "cannot write" in run.err, (args, run.err)
    assert listing(tmp_path) == before  # every node as it was, no temporary left
    assert not db.exists()


def test_a_special_file_inside_an_output_folder_stops_the_set_before_any_replace(tmp_path,
                                                                                 evolved):
    out = tmp_path / "tables"
    assert tol("db", "export", evolved, "-o", out).code == 0
    (out / "trials.csv").unlink()
    os.mkfifo(out / "trials.csv")
    before = listing(tmp_path)
    assert_refused(tol("db", "export", evolved, "-o", out), "cannot write",
                   "trials.csv", "FIFO")
    assert listing(tmp_path) == before


@pytest.mark.slow
def test_long_output_names_fit_their_temporary_and_longer_ones_are_one_line(tmp_path):
    name = "x" * 246 + ".xml"  # 250 bytes: the temporary name must shorten to fit
    run = tol("body", "export", "gecko7", "--mjcf", tmp_path / name)
    assert run.code == 0, run.err
    assert sorted(p.name for p in tmp_path.iterdir()) == [name]
    weights = "w" * 245 + ".json"
    run = tol("learn", "gecko7", "--budget", "1", "--duration", "0.1", "--db",
                   tmp_path / "w.db", "-o", tmp_path / weights, "--quiet")
    assert run.code == 0, run.err
    assert (tmp_path / weights).is_file()
    for args in (["body", "export", "gecko7", "--mjcf", tmp_path / ("y" * 300 + ".xml")],
                 ["body", "picture", "gecko7", "-o", tmp_path / ("z" * 300 + ".png")],
                 ["learn", "gecko7", "--db", tmp_path / ("d" * 300 + ".db")]):
        assert_refused(tol(*args), "more than the 255 its file system takes")
    assert {p.name for p in tmp_path.iterdir()} == {name, weights, "w.db"}


# -- 2. another program's database: tol's only if its meta table says so ------------------

def other_programs(folder: Path, evolved: Path) -> list[Path]:
    """SQLite files tol must not touch, each in rollback-journal mode (a switch to WAL
    would show in the header): a ``meta`` table of another shape, a key/value ``meta``
    without tol's version, one with a version but none of tol's tables, only a view, a
    non-numeric version in a tol database, and tol's schema from a newer tol."""
    scripts = {
        "meta_other.db": ["CREATE TABLE meta (name TEXT, created TEXT)",
                          "INSERT INTO meta VALUES ('app', 'today')"],
        "meta_kv.db": ["CREATE TABLE meta (key TEXT PRIMARY KEY, value TEXT)",
                       "INSERT INTO meta VALUES ('owner', 'someone else')"],
        "meta_version.db": ["CREATE TABLE meta (key TEXT PRIMARY KEY, value TEXT)",
                            "INSERT INTO meta VALUES ('schema_version', '3')",
                            "CREATE TABLE notes (id INTEGER PRIMARY KEY, text TEXT)"],
        "views.db": ["CREATE VIEW numbers AS SELECT 1 AS one"],
    }
    paths = []
    for name, statements in scripts.items():
        with sqlite3.connect(folder / name) as con:
            for sql in statements:
                con.execute(sql)
        paths.append(folder / name)
    for name, version in (("not_a_number.db", "three"), ("newer.db", "99")):
        path = fresh_copy(evolved, folder, name)
        with sqlite3.connect(path) as con:
            con.execute("PRAGMA journal_mode=DELETE")
            con.execute("UPDATE meta SET value = ? WHERE key = 'schema_version'", (version,))
        paths.append(path)
    return paths


@pytest.mark.slow
def test_databases_that_are_not_tols_are_refused_byte_for_byte(tmp_path, evolved):
    files = other_programs(tmp_path, evolved)
    before = {p: p.read_bytes() for p in files}
    for path in files:
        assert path.read_bytes()[18:20] == b"\x01\x01"  # rollback journal, not WAL
        for args in (["learn", "gecko7", "--budget", "1", "--duration", "0.1", "--db", path],
                     ["db", "summary", path], ["report", path, "-o", tmp_path / "r"],
                     ["db", "upgrade", path]):  # to create, read, write a folder, upgrade
            run = tol(*args)
            assert_refused(run, str(path.name))
            assert any(w in run.err for w in ("another program", "not a number", "newer")), \
                run.err
    assert {p: p.read_bytes() for p in files} == before
    assert sorted(p.name for p in tmp_path.iterdir()) == sorted(p.name for p in files)


@pytest.mark.slow
def test_a_server_database_of_another_program_is_left_as_it_was(postgres):
    from sqlalchemy import create_engine, inspect, text

    engine = create_engine(postgres)
    try:
        for statements in (["CREATE TABLE customers (id integer, name text)"],
                           ["CREATE TABLE meta (key text, value text)",
                            "INSERT INTO meta VALUES ('schema_version', 'three')"],
                           ["CREATE VIEW numbers AS SELECT 1 AS one"]):
            empty_postgres(postgres)
            with engine.begin() as con:
                for sql in statements:
                    con.execute(text(sql))
            before = set(inspect(engine).get_table_names())
            for args in (["learn", "gecko7", "--budget", "1", "--duration", "0.1", "--db",
                          postgres],
                         ["db", "summary", postgres]):
                run = tol(*args)
                assert_refused(run)
                assert "another program" in run.err or "not a number" in run.err, run.err
            assert set(inspect(engine).get_table_names()) == before
    finally:
        engine.dispose()
        empty_postgres(postgres)


# -- 5. damaged databases: named damaged, and nothing is made beside them -----------------

def damaged(folder: Path, evolved: Path) -> dict[Path, str]:
    """A page overwritten, the file cut in half, an empty file: what each is called."""
    page = fresh_copy(evolved, folder, "page.db")
    with open(page, "r+b") as f:
        f.seek(4096 * 5 + 100)
        f.write(b"\xff" * 3000)
    cut = fresh_copy(evolved, folder, "cut.db")
    os.truncate(cut, cut.stat().st_size // 2)
    empty = folder / "empty.db"
    empty.write_bytes(b"")
    return {page: "damaged", cut: "damaged", empty: "empty"}


READERS = (["db", "summary"], ["db", "best"], ["db", "export", "IN", "-o", "OUT"],
           ["report", "IN", "-o", "OUT"], ["db", "upgrade"])


@pytest.mark.slow
def test_damaged_databases_are_one_line_and_nothing_is_made_beside_them(tmp_path, evolved):
    files = damaged(tmp_path / "dbs", evolved)
    before = listing(tmp_path)
    for path, word in files.items():
        for reader in READERS:
            args = [str(path) if a == "IN" else str(tmp_path / "out") if a == "OUT" else a
                    for a in reader]
            if "IN" not in reader:
                args.append(str(path))
            assert_refused(tol(*args), path.name, word)
        for writer in (["learn", "gecko7", "--budget", "1", "--duration", "0.1", "--db", path],
                       ["evolve", "quick", "--db", path, "--quiet"]):
            if word == "damaged":  # an empty file is an empty database, tol may fill it
                assert_refused(tol(*writer), path.name, word)
    assert listing(tmp_path) == before  # no -wal or -shm, no output folder, no change


@contextlib.contextmanager
def as_user(uid: int) -> Iterator[None]:
    """This process as another user (real and effective ids, which ``os.access`` and the
    kernel check), root again afterwards (kept as the saved id)."""
    os.setresgid(uid, uid, 0)
    os.setresuid(uid, uid, 0)
    try:
        yield
    finally:
        os.setresuid(0, 0, 0)
        os.setresgid(0, 0, 0)


@pytest.mark.slow
@faults.AS_ROOT
def test_a_read_only_wal_database_is_read_by_another_user_without_a_file_made(evolved):
    folder = Path(tempfile.mkdtemp(prefix="tol-ro-", dir="/tmp"))  # others may enter it
    try:
        folder.chmod(0o777)  # its folder writable: SQLite would make -wal and -shm in it
        db = fresh_copy(evolved, folder, "ro.db")
        writer = fresh_copy(evolved, folder / "w", "w.db")  # a log left without its index
        with sqlite3.connect(writer) as con:
            con.execute("PRAGMA wal_autocheckpoint=0")
            con.execute("UPDATE experiments SET name = 'renamed'")
            con.commit()
            shutil.copy(writer, folder / "left.db")
            shutil.copy(f"{writer}-wal", folder / "left.db-wal")
        shutil.rmtree(folder / "w")
        for path in folder.iterdir():
            path.chmod(0o444)
        before = listing(folder)
        for command in (["db", "summary"], ["db", "lineage", "IN", "g1-i0"], ["learn"]):
            tol(*[evolved if a == "IN" else a for a in command])  # imports, as root
        with as_user(NOBODY):  # who may not read the Python installation
            summary = tol("db", "summary", db, cwd=folder)
            lineage = tol("db", "lineage", db, "g1-i0", cwd=folder)
            refused = tol("learn", "gecko7", "--budget", "1", "--db", db, cwd=folder)
            left = tol("db", "summary", folder / "left.db", cwd=folder)
        assert summary.code == 0 and lineage.code == 0, summary.err + lineage.err
        assert_refused(refused, "cannot write the database", "read-only file")
        assert_refused(left, "unfinished write-ahead log")
        assert listing(folder) == before
    finally:
        shutil.rmtree(folder)


# -- 3. settings that would exhaust the machine: a range for every number ------------------




def trees() -> list[type]:
    from tol.evolution.experiment import ExperimentConfig
    from tol.lab.comparison.config import ComparisonConfig
    from tol.lab.study.config import StudyConfig
    from tol.learn.config import RunConfig
    from tol.scenario.run import Settings

    return [ExperimentConfig, ComparisonConfig, StudyConfig, RunConfig, Settings]


def test_every_numeric_setting_refuses_values_no_run_can_use():
    from tol.core.settings import ConfigError, default_of, override

    for root in trees():
        for key, kind in numeric_keys(root):
            default = default_of(root, key)
            big = 2**63 if key.endswith(("seed", "seeds")) else 10**12  # seeds go to 2**63-1
            for huge in (big, -big) if kind is int else (1e300, -1e300):
                value = [huge] * len(default) if isinstance(default, list) else huge
                with pytest.raises(ConfigError, match=key.rpartition(".")[2]):
                    override(root(), {key: value})


@pytest.mark.slow
def test_the_settings_that_exhausted_the_machine_are_refused_before_a_row_is_written(tmp_path):
    from tol.execution.base import cpus

    db = tmp_path / "never.db"
    for key, value in (("learning.bo.candidates", 10**9), ("learning.bo.initial_samples", 10**9),
                       ("learning.bo.batch", 10**9), ("learning.ea.population", 10**9),
                       ("learning.trial.physics.iterations", 10**9),
                       ("learning.trial.physics.ls_iterations", 10**9),
                       ("learning.trial.physics.timestep", 1e-300),
                       ("learning.trial.weight_range", [-1e308, 1e308])):
        for command in (["learn", "gecko7"], ["evolve", "quick"]):
            setting = f"{key}={json.dumps(value)}"
            assert_refused(tol(*command, "--db", db, "--set", setting, cwd=tmp_path), key)
    for command in (["learn", "gecko7", "--db", db, "--workers", "100000000"],
                    ["evolve", "quick", "--db", db, "--workers", "100000"],
                    ["compare", "bea_vs_bo_vs_ea_quick", "--workers", "100000"],
                    ["study", "lamarck_vs_darwin", "--workers", "100000"],
                    ["evolve", "quick", "--db", db, "--workers", str(cpus() + 1), "--executor",
                     "ray"]):
        assert_refused(tol(*command, cwd=tmp_path), "--workers: must be at most")
    assert list(tmp_path.iterdir()) == []


def test_tournaments_larger_than_their_population_are_refused():
    from tol.core.settings import ConfigError, override
    from tol.evolution.experiment import ExperimentConfig
    from tol.learn.base import EAConfig

    with pytest.raises(ConfigError, match=r"selection\.tournament: must be at most population"):
        override(ExperimentConfig(), {"selection.tournament": 9})
    with pytest.raises(ConfigError, match="tournament: must be at most population"):
        EAConfig(population=4, tournament=5)


# -- 4. inputs valid on the surface: checked completely where they enter ------------------

def genome_with(path: Path, change) -> Path:
    """gecko7's genome file with ``change`` applied to its JSON, written to ``path``."""
    doc = json.loads((GENOMES / "gecko7.json").read_text())
    change(doc)
    path.write_text(json.dumps(doc))
    return path





@pytest.mark.slow
def test_genomes_that_pass_validation_build_and_those_that_would_not_are_refused(tmp_path):
    bad = {"empty.json": renamed_hinge(""), "nul.json": renamed_hinge("a\0b"),
            "surrogate.json": renamed_hinge("\ud800"),
            "version_true.json": lambda d: d.update(version=True),
            "version_float.json": lambda d: d.update(version=1.0),
            "camera_float.json": lambda d: d["modules"][0].update(camera_slot=1.0),
            "name_object.json": lambda d: d.update(name={"a": 1}),
            "name_nul.json": lambda d: d.update(name="gecko\0")}
    db = tmp_path / "never.db"
    exp = tmp_path / "e.toml"
    for name, change in bad.items():
        path = genome_with(tmp_path / name, change)
        exp.write_text(one_generation("e", 1).replace('"gecko7"', json.dumps(str(path))))
        for args in (["body", "info", path], ["learn", path, "--db", db],  # every genome
                     ["evolve", exp, "--db", db]):  # argument, and a genome a file names
            assert_refused(tol(*args), path.name)
    # the names the model builder (core, root, camera) and the worlds (floor, target, sun)
    # give their own elements work too: a module's elements are namescoped in the model
    for name in ("core", "root", "camera", "world", "floor", "target", "sun", "module/x",
                 "ünïcode", "a/b", "x" * 300):
        path = genome_with(tmp_path / "fine.json", renamed_hinge(name))
        run = tol("simulate", path, "--duration", "0.1", "--json")
        assert run.code == 0, (name, run.err)
    assert sorted(p.name for p in tmp_path.iterdir()) == sorted([*bad, "e.toml", "fine.json"])


@pytest.mark.slow
def test_integers_longer_than_python_reads_are_one_line_in_every_loader(tmp_path):
    big = "1" * 5000
    genome = tmp_path / "big.json"
    genome.write_text((GENOMES / "gecko7.json").read_text().replace('"version": 1',
                                                                     f'"version": {big}'))
    weights = tmp_path / "w.json"
    weights.write_text(f'{{"weights": [{big}]}}')
    yaml_file = tmp_path / "big.yaml"
    yaml_file.write_text(f"body:\n  id: {big}\n")
    toml_file = tmp_path / "big.toml"
    toml_file.write_text(f"seed = {big}\n")
    for args in (["body", "info", genome], ["body", "info", yaml_file],
                 ["body", "import-revolve", yaml_file, "-o", tmp_path / "o.json"],
                 ["simulate", "gecko7", "--weights", weights],
                 ["config", toml_file], ["simulate", "gecko7", "--config", toml_file],
                 ["learn", "gecko7", "--set", f"seed={big}", "--db", tmp_path / "x.db"],
                 ["db", "summary", tmp_path / "x.db", "--experiment", big],
                 ["simulate", "gecko7", "--seed", big]):
        assert_refused(tol(*args), "more than 4300 digits")
    assert not (tmp_path / "x.db").exists() and not (tmp_path / "o.json").exists()


@pytest.mark.slow
def test_ids_beyond_64_bits_name_nothing_in_every_command(tmp_path, evolved):
    beyond = str(2**63)
    for args in (["learn", "--resume", beyond, "--db", evolved],
                 ["db", "lineage", evolved, beyond], ["db", "lineage", evolved, "²"],
                 ["db", "summary", evolved, "--experiment", beyond],
                 ["db", "lineage", evolved, "g1-i0", "--experiment", beyond],
                 ["db", "best", evolved, "--experiment", beyond],
                 ["db", "best", evolved, "-n", beyond],
                 ["report", evolved, "-o", tmp_path / "r", "--experiment", beyond],
                 ["report", evolved, "-o", tmp_path / "r", "-n", beyond],
                 ["scenario", "fixed", "--robot", "gecko7", "--run", beyond, "--db", evolved]):
        run = tol(*args)
        assert_refused(run)
        assert "no " in run.err or "beyond the integers" in run.err, run.err
    from tol.core.errors import InputError
    from tol.db.rows import experiment_id, find_individual
    from tol.db.session import open_database
    from tol.lab.analysis.queries import best

    db = open_database(str(evolved), create=False)
    for call in (lambda: experiment_id(db, 2**63), lambda: find_individual(db, beyond),
                 lambda: best(db, 2**63)):
        with pytest.raises(InputError):
            call()
    assert list(tmp_path.iterdir()) == []


@pytest.mark.slow
def test_urls_and_stored_values_that_cannot_be_used_are_one_line(tmp_path, evolved):
    for url in ("sqlite:///", "sqlite:///:memory:", "sqlite://",
                f"sqlite:///{tmp_path}/t.db?timeout=nan", f"sqlite:///{tmp_path}/t.db?timeout=inf",
                f"sqlite:///{tmp_path}/t.db?timeout=-1", "/dev/null", str(tmp_path)):
        for args in (["learn", "gecko7", "--budget", "1", "--db", url],
                     ["evolve", "quick", "--db", url], ["db", "summary", url]):
            assert_refused(tol(*args, cwd=tmp_path))
    assert list(tmp_path.iterdir()) == []


# -- 6. the environment: an ASCII locale, a MUJOCO_GL that cannot render -------------------

@pytest.mark.slow  # processes of their own
def test_an_ascii_locale_gets_ascii_and_names_it_cannot_show_escaped(tmp_path, evolved):
    tree = tol_process("db", "lineage", evolved, "g1-i0", env={"LC_ALL": "C"})
    assert tree.code == 0 and tree.out.isascii(), tree.out + tree.err
    assert "`-- " in tree.out
    assert "└── " in tol("db", "lineage", evolved, "g1-i0").out  # a UTF-8 locale here
    named = genome_with(tmp_path / "named.json", lambda d: d.update(name="rôbot ünï"))
    for env in ({"LC_ALL": "C", "PYTHONUTF8": "0"}, {"PYTHONIOENCODING": "ascii"}):
        info = tol_process("body", "info", named, env=env)
        assert info.code == 0 and "Traceback" not in info.err, info.err
        assert info.out.startswith("r\\xf4bot \\xfcn\\xef:"), info.out


@pytest.mark.slow  # processes of their own
def test_a_mujoco_gl_that_cannot_render_stops_only_what_renders(tmp_path):
    assert tol_process("--version", env={"MUJOCO_GL": "bogus"}).out.startswith("tol ")
    run = tol_process("simulate", "gecko7", "--duration", "0.2", "--json",
                      env={"MUJOCO_GL": "bogus"})
    assert run.code == 0, run.err
    # MuJoCo refuses the first when imported; the second has no library on this machine
    for gl in ("bogus", "osmesa"):
        picture = tol_process("body", "picture", "gecko7", "-o", tmp_path / "p.png",
                              env={"MUJOCO_GL": gl})
        assert picture.code == 2 and "Traceback" not in picture.err, picture.err
        assert len(picture.err.strip().splitlines()) == 1, picture.err
        assert "cannot render" in picture.err and "MUJOCO_GL" in picture.err
    assert list(tmp_path.iterdir()) == []


# -- 7. signals twice: one interrupted line, no traceback ----------------------------------

@pytest.mark.slow  # processes of their own
def test_a_stop_signal_again_during_the_clean_up_changes_nothing(tmp_path):
    """Ctrl-C for a learning run, SIGTERM for an evolution with worker processes: each
    sent to the whole process group three times (see ``faults.run_signalled``)."""
    db = tmp_path / "again.db"
    learn = faults.run_signalled("learn", "gecko7", "--budget", "40", "--duration", "0.5",
                                 "--db", db, "--quiet", sig=signal.SIGINT, after_trials=10,
                                 again=True)
    assert learn.returncode == 130, learn.stderr
    assert learn.stderr.strip().splitlines() == [
        f"interrupted: resume with tol learn --resume 1 --db {db}"]
    exp = tmp_path / "two.toml"
    exp.write_text(one_generation("two", seed=2).replace("workers = 1", "workers = 2"))
    evolve = faults.run_signalled("evolve", exp, "--db", tmp_path / "two.db", "--quiet",
                                  sig=signal.SIGTERM, after_newborn="g1-i0", again=True)
    assert evolve.returncode == 130 and "Traceback" not in evolve.stderr, evolve.stderr
    assert evolve.stderr.strip().splitlines()[-1].startswith("interrupted: continue with")
    with sqlite3.connect(db) as con:
        assert con.execute("SELECT status FROM learning_runs").fetchall() == [("interrupted",)]
    with sqlite3.connect(tmp_path / "two.db") as con:
        assert con.execute("SELECT status FROM experiments").fetchall() == [("interrupted",)]


STOP_AT_IMPORT = """
import importlib.abc, os, signal, sys

WHEN = sys.argv.pop(1)


class Stop(importlib.abc.MetaPathFinder):
    def find_spec(self, name, path, target=None):
        if name == WHEN:  # Ctrl-C the moment this module starts to import
            sys.meta_path.remove(self)
            os.kill(os.getpid(), signal.SIGINT)
        return None

sys.meta_path.insert(0, Stop())
from tol.cli.entry import main
sys.exit(main())
"""


@pytest.mark.parametrize(("module", "command"), [
    ("tol.cli.trial", ["simulate", "gecko7"]),  # while the command line is imported
    ("mujoco", ["simulate", "gecko7"]),  # while a command loads MuJoCo
])
def test_ctrl_c_while_tol_starts_is_one_line_and_exit_130(module, command):
    """The console script holds a stop while it imports; one that comes inside an
    extension's import (which turns it into an ImportError) is still an interrupt."""
    run = subprocess.run([sys.executable, "-c", STOP_AT_IMPORT, module, *command], cwd=ROOT,
                         capture_output=True, text=True, timeout=120,
                         env=dict(os.environ, MUJOCO_GL="egl"))
    assert run.returncode == 130, run.stderr
    assert run.stderr.strip().splitlines() == ["tol: interrupted"], run.stderr


@pytest.mark.slow
@faults.AS_ROOT
def test_a_full_shared_memory_is_one_line_before_any_database_is_made(tmp_path):
    """In a mount namespace of its own, /dev/shm is a tiny file system filled to the brim:
    worker processes cannot start, said as such (not as a full disk), and nothing made."""
    exp = tmp_path / "shm.toml"
    exp.write_text(one_generation("shm", seed=3).replace("workers = 1", "workers = 2"))
    tol_cmd = shlex.join([sys.executable, "-c",
                          "import sys; from tol.cli.entry import main; sys.exit(main())",
                          "evolve", str(exp), "--db", str(tmp_path / "shm.db"), "--quiet"])
    script = ("mount -t tmpfs -o size=4k tmpfs /dev/shm && "
              "dd if=/dev/zero of=/dev/shm/fill bs=4k count=4 2>/dev/null; " + tol_cmd)
    run = subprocess.run(["unshare", "--mount", "--propagation", "private", "sh", "-c",
                          script], cwd=ROOT, capture_output=True, text=True, timeout=120)
    assert run.returncode == 1, run.stderr
    assert run.stderr.strip().splitlines() == [
        "tol: error: cannot start 2 worker processes: No space left on device in the shared "
        "memory (/dev/shm); free space there, or run with --workers 1"]
    assert not (tmp_path / "shm.db").exists()


# -- 8. silent accepts and wrong exits -------------------------------------------------------

@faults.AS_ROOT
def test_a_full_disk_at_creation_is_the_machines_fault_and_leaves_no_file(tmpfs):
    with open(tmpfs / "filler", "wb", buffering=0) as f:  # every free byte
        for chunk in (4096, 1):
            with contextlib.suppress(OSError):
                while True:
                    f.write(b"\0" * chunk)
    for args in (["learn", "gecko7", "--budget", "1", "--db", tmpfs / "new.db"],
                 ["evolve", "quick", "--db", tmpfs / "new.db", "--quiet"]):
        run = tol(*args)
        assert run.code == 1 and "Traceback" not in run.err, run.err
        assert run.err.strip().splitlines() == [run.err.strip()] and "disk is full" in run.err
        assert sorted(p.name for p in tmpfs.iterdir()) == ["filler"]


def test_a_refused_engine_or_robot_leaves_no_database(tmp_path):
    pytest.importorskip("ray")
    db = tmp_path / "never.db"
    # an address Ray refuses at once (one that answers not would keep it retrying)
    unreachable = ["--executor", "ray", "--address", "nonsense"]
    assert_refused(tol("evolve", "quick", "--db", db, *unreachable), "cannot start or reach")
    study = tmp_path / "s.toml"
    (tmp_path / "arm.toml").write_text(one_generation("arm", seed=1))
    study.write_text(f'[study]\nexperiments = ["arm.toml"]\nseeds = [1]\ndb = "{db}"\n'
                     f'output = "{tmp_path / "out"}"\n')
    assert_refused(tol("study", study, *unreachable), "cannot start or reach")
    empty = genome_with(tmp_path / "empty.json", renamed_hinge(""))
    comparison = tmp_path / "c.toml"
    comparison.write_text(f'[compare]\nrobots = ["{empty}"]\ndb = "{db}"\n'
                          f'output = "{tmp_path / "out"}"\n')
    assert_refused(tol("compare", comparison), "empty.json", "must not be empty")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["arm.toml", "c.toml", "empty.json",
                                                          "s.toml"]


def test_resuming_a_finished_experiment_keeps_when_it_finished(tmp_path, evolved):
    db = fresh_copy(evolved, tmp_path)
    with sqlite3.connect(db) as con:
        before = con.execute("SELECT status, finished_at FROM experiments").fetchall()
    exp = tmp_path / "small.toml"
    exp.write_text(one_generation("small", seed=3))
    run = tol("evolve", exp, "--db", db, "--resume", "--quiet")
    assert run.code == 0, run.err
    with sqlite3.connect(db) as con:
        assert con.execute("SELECT status, finished_at FROM experiments").fetchall() == before
