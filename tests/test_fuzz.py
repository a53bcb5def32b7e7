"""Fuzzing every command that reads a file, and argument values: random bytes, random
JSON, YAML and TOML, and mutations of valid files. Each run must end with exit status 0
or 2 and no traceback, and write nothing outside its temporary folder.

The commands run in this process (``tol.cli.main.main``), from a fresh temporary working
directory, so that hundreds of examples take seconds; anything but a clean exit (an
exception escaping ``main``) fails the example. Commands that would start long work on a
valid file read it the way they do without doing the work (``tol config``,
``--report-only``).
"""

from __future__ import annotations

import contextlib
import io
import json
import os
import subprocess
from pathlib import Path

import pytest
import yaml
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from tests.cli import ROOT
from tol.cli.main import main
from tol.config import toml_value
from tol.shipped import GENOMES

# A fixed count keeps the suite inside its time budget; TOL_FUZZ_EXAMPLES=2000 (say) runs
# the long profile on demand.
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
                             "workers", "size", "algorithm", "x"])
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
    out, err = io.StringIO(), io.StringIO()
    cwd = os.getcwd()
    os.chdir(tmp)
    try:
        with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
            try:
                code = main([str(a) for a in args])
            except SystemExit as e:
                code = e.code if isinstance(e.code, int) else 2
    finally:
        os.chdir(cwd)
    assert code in (0, 2), (args, code, err.getvalue()[-2000:])
    assert "Traceback" not in err.getvalue(), err.getvalue()[-2000:]
    return code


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


@FUZZ
@given(doc=mutations(json.loads((GENOMES / "babyA.json").read_text())))
def test_mutated_genomes(tmp_path_factory, repo_state, doc):
    tmp = fresh(tmp_path_factory)
    (tmp / "g.json").write_text(json.dumps(doc))
    if run(tmp, "body", "info", tmp / "g.json") == 0:
        run(tmp, "simulate", tmp / "g.json", "--duration", "0.2", "--json")


short = st.one_of(st.floats(max_value=1.0), st.floats(min_value=1e4))  # no long trials
values = {"--duration": short.map(str),
          "--seed": st.one_of(st.integers(-10**25, 10**25).map(str), st.floats().map(str)),
          "--target-angle": st.floats().map(str)}


@FUZZ
@given(flag_value=st.sampled_from(sorted(values)).flatmap(
    lambda f: st.tuples(st.just(f), st.one_of(values[f], st.text(max_size=8)))))
def test_random_argument_values(tmp_path_factory, repo_state, flag_value):
    flag, value = flag_value
    tmp = fresh(tmp_path_factory)
    duration = [] if flag == "--duration" else ["--duration", "0.2"]
    run(tmp, "simulate", GENOMES / "gecko7.json", *duration, f"{flag}={value}")
