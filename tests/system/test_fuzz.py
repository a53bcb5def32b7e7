"""Fuzzing every command that reads a file, and argument values: random bytes, random
JSON, YAML and TOML, and mutations of valid files; and the classes of issue 19: special
files as outputs, SQLite files of other programs, settings out of any usable range, odd
module ids and names, ids beyond 64 bits, output encodings that cannot show everything.
Each run must end with exit status 0 or 2 and no traceback, and write nothing outside
its temporary folder.

The commands run in this process (``tol.cli.main.main``), from a fresh temporary working
directory, so that hundreds of examples take seconds; anything but a clean exit (an
exception escaping ``main``) fails the example. Commands that would start long work on a
valid file read it the way they do without doing the work (``tol config``,
``--report-only``).
"""

from __future__ import annotations

import json
import os
import sqlite3
import stat
import subprocess
from pathlib import Path

import pytest
import yaml
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from tests.cli import ROOT, tol
from tests.helpers import renamed_hinge
from tol.core.settings import toml_value
from tol.core.shipped import GENOMES

# A fixed count keeps the suite inside its time budget; TOL_FUZZ_EXAMPLES=2000 (say) runs
# the long profile on demand.
# Sweeps over many generated inputs: the full suite (CI) runs them, the quick profile not.
pytestmark = pytest.mark.slow

FUZZ = settings(max_examples=int(os.environ.get("TOL_FUZZ_EXAMPLES", "25")), deadline=None,
                derandomize=True,
                suppress_health_check=[HealthCheck.function_scoped_fixture,
                                       HealthCheck.too_slow])

scalars = st.one_of(st.none(), st.booleans(), st.integers(-10**30, 10**30),
                    st.floats(allow_nan=True, allow_infinity=True), st.text(max_size=12))
json_values = st.recursive(scalars, lambda kids: st.one_of(
    st.lists(kids, max_size=4), st.dictionaries(st.text(max_size=8), kids, max_size=4)),
    max_leaves=20)
toml_keys = st.sampled_from(["name", "seed", "generations", "db", "budget", "duration",
                             "learning", "population", "selection", "execution", "compare",
                             "study", "world", "trial", "bo", "ea", "bea", "robots", "seeds",
                             "workers", "size", "learner", "x"])
toml_scalars = st.one_of(st.booleans(), st.integers(-10**20, 10**20),
                         st.floats(allow_nan=False, allow_infinity=False),
                         st.text(alphabet="abcxyz019 ./-", max_size=10))
toml_tables = st.recursive(
    st.dictionaries(toml_keys, toml_scalars, max_size=4),
    lambda kids: st.dictionaries(toml_keys, st.one_of(toml_scalars, kids,
                                                      st.lists(toml_scalars, max_size=3)),
                                 max_size=4), max_leaves=12)


def toml_text(d: dict) -> str:
    """A TOML document from nested dicts (tables for dicts, inline values otherwise)."""
    lines: list[str] = []

    def table(prefix: str, d: dict) -> None:
        subs = {k: v for k, v in d.items() if isinstance(v, dict)}
        for k, v in d.items():
            if not isinstance(v, dict):
                lines.append(f"{k} = {toml_value(v)}")
        for k, v in subs.items():
            name = f"{prefix}.{k}" if prefix else k
            lines.append(f"[{name}]")
            table(name, v)

    table("", d)
    return "\n".join(lines) + "\n"


def run(tmp: Path, *args: object) -> int:
    """``tol ARGS`` in this process, from ``tmp``; the exit status."""
    result = tol(*args, cwd=tmp)
    assert result.code in (0, 2), (args, result.code, result.err[-2000:])
    assert "Traceback" not in result.err, result.err[-2000:]
    return result.code


@pytest.fixture(scope="module")
def repo_state():
    """The repository's files must be the same after the fuzzing as before."""
    def state() -> str:
        return subprocess.run(["git", "status", "--porcelain", "--untracked-files=all"],
                              cwd=ROOT, capture_output=True, text=True).stdout

    before = state()
    yield
    assert state() == before


def fresh(tmp_path_factory) -> Path:
    return tmp_path_factory.mktemp("fuzz")


FILE_COMMANDS = {
    "genome.json": lambda f: ["body", "info", f],
    "genome.yaml": lambda f: ["body", "import-revolve", f, "-o", "out.json"],
    "weights.json": lambda f: ["simulate", GENOMES / "gecko7.json", "--weights", f,
                               "--duration", "0.2"],
    "trial.toml": lambda f: ["simulate", GENOMES / "gecko7.json", "--config", f,
                             "--duration", "0.2"],
    "experiment.toml": lambda f: ["config", f],
    "comparison.toml": lambda f: ["compare", f, "--report-only"],
    "study.toml": lambda f: ["study", f, "--report-only"],
    "database.db": lambda f: ["db", "summary", f],
}


@FUZZ
@given(name=st.sampled_from(sorted(FILE_COMMANDS)), data=st.binary(max_size=300))
def test_random_bytes(tmp_path_factory, repo_state, name, data):
    tmp = fresh(tmp_path_factory)
    (tmp / name).write_bytes(data)
    run(tmp, *FILE_COMMANDS[name](tmp / name))


@FUZZ
@given(name=st.sampled_from(["genome.json", "genome.yaml", "weights.json"]),
       value=json_values)
def test_random_json_and_yaml(tmp_path_factory, repo_state, name, value):
    tmp = fresh(tmp_path_factory)
    text = yaml.safe_dump(value) if name.endswith(".yaml") else json.dumps(value)
    (tmp / name).write_text(text)
    run(tmp, *FILE_COMMANDS[name](tmp / name))


@FUZZ
@given(name=st.sampled_from(["trial.toml", "experiment.toml", "comparison.toml",
                             "study.toml"]), table=toml_tables)
def test_random_toml(tmp_path_factory, repo_state, name, table):
    tmp = fresh(tmp_path_factory)
    (tmp / name).write_text(toml_text(table))
    run(tmp, *FILE_COMMANDS[name](tmp / name))


def mutations(valid: dict) -> st.SearchStrategy:
    """A valid document with one value replaced, or one key dropped or added."""
    paths = []

    def walk(d, prefix):
        if isinstance(d, dict):
            for k, v in d.items():
                paths.append((*prefix, k))
                walk(v, (*prefix, k))
        elif isinstance(d, list):
            for i, v in enumerate(d):
                paths.append((*prefix, i))
                walk(v, (*prefix, i))

    walk(valid, ())

    def mutate(args):
        path, new, drop = args
        doc = json.loads(json.dumps(valid))
        target = doc
        for p in path[:-1]:
            target = target[p]
        if drop and isinstance(target, dict):
            del target[path[-1]]
        else:
            target[path[-1]] = new
        return doc

    return st.tuples(st.sampled_from(paths), json_values, st.booleans()).map(mutate)


def test_mutated_genomes(tmp_path_factory, repo_state):
    """Mutations of a valid genome are refused in one line or simulated; the sweep meets
    both (a property that every example passes by being refused would test nothing)."""
    accepted: list[bool] = []

    @FUZZ
    @given(doc=mutations(json.loads((GENOMES / "babyA.json").read_text())))
    def mutated(doc):
        tmp = fresh(tmp_path_factory)
        (tmp / "g.json").write_text(json.dumps(doc))
        accepted.append(run(tmp, "body", "info", tmp / "g.json") == 0)
        if accepted[-1]:
            run(tmp, "simulate", tmp / "g.json", "--duration", "0.2", "--json")

    mutated()
    assert any(accepted) and not all(accepted), accepted


short = st.one_of(st.floats(max_value=1.0), st.floats(min_value=1e4))  # no long trials
values = {"--duration": short.map(str),
          "--seed": st.one_of(st.integers(-10**25, 10**25).map(str), st.floats().map(str)),
          "--target-angle": st.floats().map(str)}


def test_random_argument_values(tmp_path_factory, repo_state):
    """Any value of a trial's flags is refused in one line or simulated; the sweep meets
    both."""
    accepted: list[bool] = []

    @FUZZ
    @given(flag_value=st.sampled_from(sorted(values)).flatmap(
        lambda f: st.tuples(st.just(f), st.one_of(values[f], st.text(max_size=8)))))
    def argument(flag_value):
        flag, value = flag_value
        tmp = fresh(tmp_path_factory)
        duration = [] if flag == "--duration" else ["--duration", "0.2"]
        accepted.append(run(tmp, "simulate", GENOMES / "gecko7.json", *duration,
                            f"{flag}={value}") == 0)

    argument()
    assert any(accepted) and not all(accepted), accepted


# -- the classes of issue 19 ------------------------------------------------------------

@pytest.fixture(scope="module")
def tol_db(tmp_path_factory) -> Path:
    """An empty tol database (every table, no rows) for the commands that read one."""
    from tol.db.session import open_database

    path = tmp_path_factory.mktemp("fuzzdb") / "tol.db"
    open_database(str(path)).close()
    return path


def make_special(path: Path, kind: str) -> None:
    """A file tol must never replace: a device node (as /dev/null), a FIFO, a socket, a
    symbolic link, made here."""
    import socket

    if kind == "device":
        os.mknod(path, stat.S_IFCHR | 0o666, os.makedev(1, 3))
    elif kind == "fifo":
        os.mkfifo(path)
    elif kind == "socket":
        with socket.socket(socket.AF_UNIX) as sock:
            sock.bind(str(path))
    else:
        path.symlink_to(path.with_name("target"))


WRITERS = {  # a command that writes, and the suffix of what it writes
    ".json": lambda out, db: ["learn", "gecko7", "--db", db, "-o", out],
    ".xml": lambda out, db: ["body", "export", "gecko7", "--mjcf", out],
    ".png": lambda out, db: ["body", "picture", "gecko7", "-o", out],
    ".webm": lambda out, db: ["render", "gecko7", "-o", out],
    ".npz": lambda out, db: ["vision", "train", "--n", "1", "-o", out],
    "": lambda out, db: ["db", "export", db, "-o", out],
}
KINDS = ["fifo", "socket", "link", *(["device"] if os.geteuid() == 0 else [])]


@FUZZ
@given(suffix=st.sampled_from(sorted(WRITERS)), kind=st.sampled_from(KINDS),
       name=st.text(alphabet="abcxyz019 ._-", min_size=1, max_size=40))
def test_special_files_as_outputs_are_never_replaced(tmp_path_factory, repo_state, tol_db,
                                                     suffix, kind, name):
    tmp = fresh(tmp_path_factory)
    out = tmp / f"{name.strip('.') or 'out'}{suffix}"
    make_special(out, kind)
    before = os.lstat(out)
    assert run(tmp, *WRITERS[suffix](out, tmp / "new.db")) == 2
    after = os.lstat(out)
    assert (stat.S_IFMT(after.st_mode), after.st_rdev) == (stat.S_IFMT(before.st_mode),
                                                           before.st_rdev)
    assert {p.name for p in tmp.iterdir()} <= {out.name, "target"}


names = st.one_of(st.sampled_from(["meta", "learning_runs", "trials", "genomes", "x", "v"]),
                  st.text(alphabet="abcdefgh_", min_size=1, max_size=8))
versions = st.one_of(st.sampled_from(["3", "99", "0", "-1", "3.0", " 3", "three", ""]),
                     st.integers(-10**20, 10**20).map(str), st.text(max_size=6))
statements = st.one_of(
    st.tuples(st.just("table"), names, st.lists(names, min_size=1, max_size=3, unique=True)),
    st.tuples(st.just("view"), names, st.just([])),
    st.tuples(st.just("version"), versions, st.just([])))


@FUZZ
@given(schema=st.lists(statements, min_size=1, max_size=5))
def test_databases_of_other_programs_are_left_byte_for_byte(tmp_path_factory, repo_state,
                                                            schema):
    tmp = fresh(tmp_path_factory)
    path = tmp / "other.db"
    con = sqlite3.connect(path)
    try:
        for kind, name, columns in schema:
            try:
                if kind == "table":
                    con.execute(f'CREATE TABLE "{name}" ({", ".join(map(repr, columns))})')
                elif kind == "view":
                    con.execute(f'CREATE VIEW "{name}" AS SELECT 1')
                else:
                    con.execute("CREATE TABLE IF NOT EXISTS meta (key TEXT, value TEXT)")
                    con.execute("INSERT INTO meta VALUES ('schema_version', ?)", (name,))
            except sqlite3.OperationalError:  # a name taken twice, say
                pass
        con.commit()
    finally:
        con.close()
    before = path.read_bytes()
    for args in (["db", "summary", path],
                 ["learn", "gecko7", "--budget", "1", "--duration", "0.1", "--db", path]):
        assert run(tmp, *args) == 2
    assert path.read_bytes() == before
    assert [p.name for p in tmp.iterdir()] == ["other.db"]


def numeric_settings() -> list[tuple[str, object]]:
    """Every numeric key of an experiment file, with its field (its bounds)."""
    from tests.helpers import numeric_keys
    from tol.core.settings import field_of
    from tol.evolution.experiment import ExperimentConfig

    return [(key, field_of(ExperimentConfig, key)[1])
            for key, _ in numeric_keys(ExperimentConfig)]


extremes = st.one_of(st.integers(-10**30, 10**30), st.sampled_from([2**63, 2**63 - 1, -2**63]),
                     st.floats(allow_nan=False, allow_infinity=False),
                     st.sampled_from([1e-300, -1e-300, 1e308, 0.0, -0.0]))


def test_accepted_settings_lie_in_their_declared_range(tmp_path_factory, repo_state):
    """Any extreme value of a numeric setting is refused in one line or lies in the
    setting's declared range and survives storage; the sweep meets both."""
    from tol.core.settings import default_of, from_dict, override, to_dict
    from tol.evolution.experiment import ExperimentConfig

    accepted: list[bool] = []

    @FUZZ
    @given(setting=st.sampled_from(numeric_settings()), value=extremes)
    def extreme(setting, value):
        key, field = setting
        tmp = fresh(tmp_path_factory)
        default = default_of(ExperimentConfig, key)
        value = [value] * len(default) if isinstance(default, list) else value
        *tables, last = key.split(".")
        (tmp / "e.toml").write_text(toml_text({"name": "e", **_nested(tables, {last: value})}))
        accepted.append(run(tmp, "config", tmp / "e.toml") == 0)
        if accepted[-1]:
            config = override(ExperimentConfig(), {key: value})
            low, high, positive = (field.metadata.get(k) for k in ("low", "high", "positive"))
            for v in value if isinstance(value, list) else [value]:
                assert (low is None or v >= low) and (high is None or v <= high), (key, v)
                assert not positive or v > 0, (key, v)
            assert from_dict(ExperimentConfig, to_dict(config)) == config

    extreme()
    assert any(accepted) and not all(accepted), accepted


def _nested(tables: list[str], leaf: dict) -> dict:
    for table in reversed(tables):
        leaf = {table: leaf}
    return leaf


odd_names = st.one_of(
    st.sampled_from(["core", "root", "world", "floor", "target", "camera", "", "\0", "a\0b",
                     "\ud800", "a\nb", "\t", "²", "x" * 300, "../x", "Core", "module/x"]),
    st.text(max_size=12))


def holdable(text: object) -> bool:
    """Text every stage can hold: a string, not empty, valid Unicode, no control
    character but a tab (what a module id and a genome's name must be)."""
    if not isinstance(text, str) or not text:
        return False
    try:
        text.encode("utf-8")
    except UnicodeEncodeError:
        return False
    return not any((ord(c) < 0x20 and c != "\t") or ord(c) == 0x7F for c in text)


@FUZZ
@given(module=odd_names, genome_name=st.one_of(odd_names, st.integers(), st.none()))
def test_odd_ids_and_names_are_refused_or_work_everywhere(tmp_path_factory, repo_state,
                                                         module, genome_name):
    """A module id or a genome name is refused exactly when it is not text every stage
    holds (or the id is another module's, or the name longer than the records keep);
    any other works everywhere, the names the
    model builder and the world give their own elements included (modules are
    namescoped in the model)."""
    tmp = fresh(tmp_path_factory)
    doc = json.loads((GENOMES / "gecko7.json").read_text())
    before = [m["id"] for m in doc["modules"]]
    renamed_hinge(module)(doc)
    hinge = next(iter(set(before) - {m["id"] for m in doc["modules"]}), module)  # renamed
    others = set(before) - {hinge}
    if genome_name is not None:
        doc["name"] = genome_name
    (tmp / "g.json").write_text(json.dumps(doc))
    from tol.core.text import MAX_NAME

    works = holdable(module) and module not in others and (
        genome_name is None or (holdable(genome_name) and len(genome_name) <= MAX_NAME))
    assert (run(tmp, "body", "info", tmp / "g.json") == 0) == works, (module, genome_name)
    if works:
        assert run(tmp, "simulate", tmp / "g.json", "--duration", "0.1", "--json") == 0
        assert run(tmp, "body", "export", tmp / "g.json", "--mjcf", tmp / "m.xml") == 0
        assert run(tmp, "learn", tmp / "g.json", "--budget", "1", "--duration", "0.1",
                   "--db", tmp / "l.db", "--quiet") == 0


ids = st.one_of(st.integers(-2**70, 2**70).map(str), st.sampled_from(["²", "٣", "1e3", "0x10",
                                                                       " 1", "1_000", "-0"]),
                st.text(alphabet="0123456789", min_size=19, max_size=30))


@FUZZ
@given(value=ids, command=st.sampled_from([
    ["db", "lineage", "DB", "ID"], ["db", "summary", "DB", "--experiment", "ID"],
    ["db", "best", "DB", "-n", "ID"], ["learn", "--resume", "ID", "--db", "DB"],
    ["scenario", "fixed", "--robot", "gecko7", "--run", "ID", "--db", "DB"],
    ["report", "DB", "-o", "out", "--experiment", "ID"]]))
def test_odd_ids_name_nothing_or_something(tmp_path_factory, repo_state, tol_db, value, command):
    tmp = fresh(tmp_path_factory)
    run(tmp, *[tol_db if a == "DB" else value if a == "ID" else a for a in command])
    assert list(tmp.iterdir()) == []


def test_output_encodings_that_cannot_show_a_name_escape_it(tmp_path_factory, repo_state):
    """A genome's name that the terminal's encoding cannot hold is printed with escapes
    (``\\xfc``), never stopping the command; the sweep shows some names."""
    import contextlib
    import io
    import sys

    from tol.cli.main import main

    shown: list[bool] = []

    @FUZZ
    @given(name=st.text(min_size=1, max_size=16).filter(lambda t: t.isprintable()),
           encoding=st.sampled_from(["ascii", "latin-1", "cp1252", "utf-8"]))
    def encoded(name, encoding):
        tmp = fresh(tmp_path_factory)
        doc = json.loads((GENOMES / "gecko7.json").read_text())
        doc["name"] = name
        (tmp / "g.json").write_text(json.dumps(doc))
        raw = io.BytesIO()
        out = io.TextIOWrapper(raw, encoding=encoding)  # a terminal of that encoding
        saved = sys.stdout
        sys.stdout = out
        try:
            with contextlib.redirect_stderr(io.StringIO()):
                code = main(["body", "info", str(tmp / "g.json")])
            out.flush()
        finally:
            sys.stdout = saved
        assert code in (0, 2)
        shown.append(code == 0)
        if code == 0:  # the name as this encoding holds it: itself, or with escapes
            text = raw.getvalue().decode(encoding)
            assert text.startswith(name.encode(encoding, "backslashreplace").decode(encoding)
                                   + ": "), (name, encoding, text[:80])

    encoded()
    assert any(shown), shown


# -- plug-ins that misbehave ---------------------------------------------------------------

ODD_VALUES = ["None", "'x'", "float('nan')", "float('inf')", "1 + 2j", "[]", "{}", "10**400",
              "1e308", "object()", "(0.5,)", "[[0.5] * 3]", "np.zeros((2, 2))",
              "np.full((1, self.dim), 0.5, dtype=complex)", "np.array(['a'] * self.dim)",
              "np.full((1, self.dim), 0.5)", "[0.5] * self.dim", "(np.full(self.dim, 2.0), 1.0)",
              "(np.full(self.dim, 0.5), float('nan'))", "{'fitness': float('nan')}",
              "{'fitness': 1.0, 'path_length': 2.0}", "{'spread': np.nan}"]
RAISED = ["ValueError('x')", "KeyError(3)", "ZeroDivisionError()", "RecursionError()",
          "MemoryError()", "SystemExit(0)", "SystemExit(3)", "SystemExit('bye')",
          "StopIteration()", "GeneratorExit()", "AssertionError()"]
misbehaviours = st.tuples(
    st.sampled_from(["__init__", "ask", "tell", "best", "record", "task"]),
    st.one_of(st.sampled_from(RAISED).map(lambda e: f"raise {e}"),
              st.sampled_from(ODD_VALUES).map(lambda v: f"return {v}"),
              st.just("os.chdir('/')"), st.just("np.random.seed(1)")))

WELL_BEHAVED = {
    "__init__": "self.dim, self.rng = dim, np.random.default_rng(seed)",
    "ask": "return self.rng.random((2, self.dim))",
    "tell": "self.last = (np.array(x), np.array(y))",
    "best": "return self.last[0][0], float(self.last[1][0])",
    "record": "return {'told': 1}",
    "task": "return float(trajectory[-1, 1])",
}


def plugin_source(where: str, act: str) -> str:
    """A learner and a task of the user's, well behaved except ``where``, which ``act``s."""
    body = dict(WELL_BEHAVED)
    indent = " " * (4 if where == "task" else 8)
    body[where] = act if act.startswith(("raise", "return")) else f"{act}\n{indent}{body[where]}"
    signature = {"__init__": "self, dim, seed", "ask": "self",
                 "tell": "self, x, y, sim_seconds=None", "best": "self", "record": "self"}
    methods = "".join(f"    def {m}({signature[m]}):\n        {body[m]}\n" for m in signature)
    return (f"import os\nimport numpy as np\n\n\nclass Learner:\n{methods}\n\n"
            f"def task(trajectory):\n    {body['task'].replace('self.dim', '3')}\n")


@FUZZ
@given(misbehaviour=misbehaviours, evolve=st.booleans())
def test_misbehaving_plugins_end_in_one_line_and_leave_the_database_whole(
        tmp_path_factory, repo_state, misbehaviour, evolve):
    """Whatever a learner or a task raises or returns, tol ends with exit 0, 1 or 2, one
    line if not 0, no traceback, and a database that is whole, its runs done or failed."""
    from tests.cli import tiny_experiment

    tmp = fresh(tmp_path_factory)
    name = f"odd_{abs(hash(misbehaviour)) % 10**8}_{tmp.name.replace('-', '_')}"
    (tmp / f"{name}.py").write_text(plugin_source(*misbehaviour))
    if evolve:
        (tmp / "e.toml").write_text(tiny_experiment(
            "odd", 1, size=2, budget=4, duration=0.3, extra=f'[world]\ntask = "{name}:task"\n')
            .replace("[learning]\n", f'[learning]\nlearner = "{name}:Learner"\n'))
        args = ["evolve", "e.toml", "--db", "d.db", "--quiet"]
    else:
        args = ["learn", "gecko7", "--learner", f"{name}:Learner", "--set",
                f"world.task={name}:task", "--budget", "4", "--duration", "0.3", "--db", "d.db",
                "--quiet"]
    result = tol(*args, cwd=tmp)
    assert result.code in (0, 1, 2) and "Traceback" not in result.err, result.err[-2000:]
    if result.code:
        assert len(result.err.strip().splitlines()) == 1, result.err
    assert Path.cwd() != Path("/")
    if (tmp / "d.db").exists():
        with sqlite3.connect(tmp / "d.db") as con:
            assert con.execute("PRAGMA integrity_check").fetchone() == ("ok",)
            statuses = {s for (s,) in con.execute("SELECT status FROM learning_runs")}
        assert statuses <= {"done", "failed"}, statuses
