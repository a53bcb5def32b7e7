"""The shape of the code: no import cycles, and a command line that starts light."""

from __future__ import annotations

import os
import re
import subprocess
import sys
from pathlib import Path

from tests.cli import ROOT, leaf_commands
from tests.helpers import house, imports

PACKAGE = ROOT / "tol"
HEAVY = ("numpy", "sqlalchemy", "networkx", "mujoco", "sklearn", "scipy", "cv2", "matplotlib")


def cycles(edges: dict[str, set[str]]) -> list[tuple[str, str]]:
    """Pairs that reach each other (each cycle shows as at least one pair)."""
    reach = {}
    for start in edges:
        seen, todo = set(), list(edges[start])
        while todo:
            n = todo.pop()
            if n not in seen:
                seen.add(n)
                todo.extend(edges[n])
        reach[start] = seen
    return sorted((a, b) for a in edges for b in reach[a] if a < b and a in reach[b])


def test_no_import_cycle_between_files():
    assert cycles(imports()) == []


def test_no_import_cycle_between_packages():
    def package(m: str) -> str:
        return ".".join(m.split(".")[:2])

    edges: dict[str, set[str]] = {}
    for m, targets in imports().items():
        edges.setdefault(package(m), set()).update(
            package(t) for t in targets if package(t) != package(m))
    for targets in list(edges.values()):
        for t in targets:
            edges.setdefault(t, set())
    assert cycles(edges) == []


def test_the_kernel_imports_no_domain_package_and_the_top_level_is_the_face():
    """``tol.core`` stands below every stage: it imports only itself (and the standard
    library or third-party packages); ``tol/`` holds packages and its face alone."""
    above = {m: sorted(t for t in targets if not t.startswith("tol.core"))
             for m, targets in imports().items() if m.startswith("tol.core")}
    assert {m: t for m, t in above.items() if t} == {}
    assert sorted(f.name for f in PACKAGE.glob("*.py")) == ["__init__.py"]


def test_import_tol_leaves_the_import_system_as_it_was():
    """Only a MUJOCO_GL that MuJoCo would refuse installs the fallback that keeps such a
    value from stopping the commands that never render (tol.sim.gl)."""
    probe = ("import sys\nbefore = list(sys.meta_path)\nimport tol\n"
             "print(sys.meta_path == before)\n")
    for value, unchanged in (("egl", "True"), (None, "True"), ("bogus", "False")):
        env = {k: v for k, v in os.environ.items() if k != "MUJOCO_GL"}
        if value is not None:
            env["MUJOCO_GL"] = value
        run = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True,
                             cwd=ROOT, env=env, timeout=60)
        assert run.stdout.strip() == unchanged, (value, run.stderr)


def test_the_records_know_no_domain_package():
    """``tol.db`` stores what the stages hand it (a genome's facts, a run's values): it
    imports the kernel and itself only, so the newborn's way into the database never runs
    back down the house."""
    outside = {m: sorted(t for t in targets if not t.startswith(("tol.core", "tol.db")))
               for m, targets in imports().items() if m.startswith("tol.db")}
    assert {m: t for m, t in outside.items() if t} == {}


def test_help_imports_nothing_heavy():
    """``tol --help`` and the help of every command and subcommand (``tol db export
    --help``) load none of the numerical, simulation, database, learning, vision or plotting
    libraries: a command's help is its parser alone. Each help is asked in turn in one
    process, and what each one loaded first is named."""
    probe = (
        "import sys, contextlib, io\n"
        "sys.path.insert(0, '.')\n"
        "from tests.cli import leaf_commands\n"
        "from tol.cli.main import build_parser, main\n"
        "commands = [c.split() for c, _ in leaf_commands(build_parser())]\n"
        "for argv in [['--help']] + [[*c, '--help'] for c in commands]:\n"
        "    with contextlib.redirect_stdout(io.StringIO()), contextlib.suppress(SystemExit):\n"
        "        main(argv)\n"
        f"    loaded = sorted(m for m in {HEAVY!r} if m in sys.modules)\n"
        "    if loaded:\n"
        "        print(' '.join(argv), loaded)\n"
        "        break\n"
        "print(len(commands), 'commands')\n")
    run = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True,
                         cwd=Path(ROOT), timeout=120)
    assert run.returncode == 0, run.stderr
    from tol.cli.main import build_parser

    n = len(list(leaf_commands(build_parser())))
    assert run.stdout.strip() == f"{n} commands" and n > 20


def test_the_list_of_commands_loads_no_command_and_no_library():
    """``tol --help`` lists the commands from their table (tol.cli.commands) alone: no
    command's module, no numpy, SQLAlchemy, networkx or MuJoCo; a command's own help loads
    its module only."""
    probe = (
        "import sys, contextlib, io\n"
        "from tol.cli.main import main\n"
        "with contextlib.redirect_stdout(io.StringIO()), contextlib.suppress(SystemExit):\n"
        "    main(sys.argv[1:])\n"
        "print(sorted(m for m in sys.modules if m.split('.')[0] in "
        "('numpy', 'sqlalchemy', 'networkx', 'mujoco') and '.' not in m"
        " or m.startswith('tol.cli.') and m not in ('tol.cli.main', 'tol.cli.commands', "
        "'tol.cli.common')))\n")
    for argv, loaded in ([["--help"], "[]"], [["config", "--help"], "['tol.cli.config']"]):
        run = subprocess.run([sys.executable, "-c", probe, *argv], capture_output=True,
                             text=True, cwd=Path(ROOT), timeout=120)
        assert run.returncode == 0, run.stderr
        assert run.stdout.strip() == loaded, (argv, run.stdout)


def test_every_command_says_what_it_does_and_every_option_what_it_means():
    import argparse

    from tol.cli.main import build_parser

    missing = []
    for name, sub in leaf_commands(build_parser()):
        if not sub.description:
            missing.append(f"{name}: no description")
        missing += [f"{name} {a.option_strings or a.dest}: no help" for a in sub._actions
                    if a.help is None and not isinstance(a, argparse._HelpAction)]
    assert missing == []
    assert len(list(leaf_commands(build_parser()))) > 20  # the walk reaches the commands


def test_a_set_key_outside_the_commands_scope_is_refused_naming_the_scope(tmp_path):
    from tests.cli import assert_refused, tol

    assert_refused(tol("simulate", "gecko7", "--set", "learning.bo.kappa=2.0", cwd=tmp_path),
                   "learning.bo.kappa is not a key this command uses",
                   "learning.trial.*, world.*")
    assert_refused(tol("body", "picture", "gecko7", "-o", "x.png", "--set",
                       "learning.trial.duration=5", cwd=tmp_path), "world.*")
    assert not list(tmp_path.iterdir())


def test_no_test_module_imports_another():
    """Shared helpers live in tests/helpers.py, tests/cli.py, tests/faults.py and the
    other helper modules, so that a test module can be read, run or moved on its own."""
    modules = sorted(Path(ROOT, "tests").rglob("test_*.py"))
    assert len(modules) > 30
    offenders = [f"{m.name}: {line.strip()}" for m in modules
                 for line in m.read_text().splitlines()
                 if re.match(r"\s*(from tests\.test_\w+ import|import tests\.test_)", line)]
    assert offenders == []


def test_the_tests_are_grouped_by_the_package_they_test():
    """A test module sits in the folder of the package it tests (``tests/genome/`` for
    ``tol/genome/``), the sweeps across the whole system in ``tests/system/``, so a
    newcomer finds a change's tests where its code is; the folder above holds only the
    shared helpers and fixtures."""
    tests = Path(ROOT, "tests")
    assert not list(tests.glob("test_*.py"))
    packages = {p.name for p in PACKAGE.iterdir() if (p / "__init__.py").exists()}
    folders = {f.parent.name for f in tests.rglob("test_*.py")}
    assert folders - packages == {"system"}


def test_contributing_draws_the_house_as_it_stands():
    text = (ROOT / "CONTRIBUTING.md").read_text()
    drawn = re.search(r"<!-- house -->\n(.*?)<!-- end -->", text, re.S)
    assert drawn, "CONTRIBUTING.md does not draw the house"
    assert drawn.group(1) == house(), \
        "the house changed: paste python -c 'from tests.helpers import house; print(house())'"


def test_the_learner_has_one_name():
    """The learner is called so in settings, flags, records and code; "algorithm" and
    "optimizer" survive only where older records are read: the migrations that rename
    them, the renamed keys (``RENAMED``) and the reading of stored settings
    (``upgrade_stored``); method names keep theirs (``BayesianOptimizer``)."""
    import ast

    old = re.compile(r"\balgo(rithm)?s?\b|optimi[sz]er", re.IGNORECASE)
    offenders = []
    for path in sorted(PACKAGE.rglob("*.py")):
        if path.name == "migrations.py":
            continue
        text = path.read_text()
        reading = {n for f in ast.walk(ast.parse(text)) if isinstance(f, ast.FunctionDef)
                   and f.name == "upgrade_stored"
                   for n in range(f.lineno, (f.end_lineno or f.lineno) + 1)}
        offenders += [f"{path.relative_to(ROOT)}:{n}: {line.strip()}"
                      for n, line in enumerate(text.splitlines(), 1)
                      if old.search(line.replace("BayesianOptimizer", "").replace(
                          "Evolutionary Algorithm", ""))
                      and n not in reading and "RENAMED" not in line]
    assert offenders == []
