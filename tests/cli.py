"""Running the real ``tol`` command: in this process (:func:`tol`: the same ``main`` with
its streams captured and its exit status returned), or in a process of its own
(:func:`tol_process`) where the process boundary is what a test is about."""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


@dataclass
class Run:
    code: int
    out: str
    err: str

    def json(self):
        return json.loads(self.out)


def tol_process(*args: object, cwd: Path | None = None, timeout: float = 300,
                env: dict[str, str] | None = None) -> Run:
    """``tol ARGS`` in a process of its own, ``env`` on top of this process's environment:
    where the process is the point (signals, a kill, the environment, what a shell sees)."""
    p = subprocess.run([sys.executable, "-m", "tol.cli.main", *map(str, args)],
                       capture_output=True, text=True, cwd=cwd or ROOT, timeout=timeout,
                       env={**os.environ, "MUJOCO_GL": os.environ.get("MUJOCO_GL", "egl"),
                            **(env or {})})
    return Run(p.returncode, p.stdout, p.stderr)


def tol_started(*args: object, cwd: Path | None = None, pipes: bool = False,
                env: dict[str, str] | None = None) -> subprocess.Popen:
    """``tol ARGS`` started as a process of its own, for a test that waits on it, signals
    it or kills it: its output read through pipes (``pipes``) or thrown away, ``env`` on
    top of this process's environment."""
    stream = subprocess.PIPE if pipes else subprocess.DEVNULL
    return subprocess.Popen([sys.executable, "-m", "tol.cli.main", *map(str, args)],
                            cwd=cwd or ROOT, stdout=stream, stderr=stream, text=True,
                            env={**os.environ, "MUJOCO_GL": os.environ.get("MUJOCO_GL", "egl"),
                                 **(env or {})})


def tol(*args: str, cwd: Path | None = None) -> Run:
    """``tol ARGS`` run by this process's ``main``: stdout, stderr and the exit status as a
    subprocess would give them (argparse's own exits included; ``sys.argv`` as the
    command's), the working directory, ``sys.argv`` and the SIGTERM handler restored
    afterwards. Most tests run the command line so: a process start costs more than most
    commands."""
    import contextlib
    import gc
    import io
    import signal

    from tol.cli.main import main

    out, err = io.StringIO(), io.StringIO()
    here, handler, argv = Path.cwd(), signal.getsignal(signal.SIGTERM), sys.argv
    # What lived before the command is none of its garbage: frozen, it is left out of the
    # collection below, which then scans only what the command made (a full collection of
    # a test process's heap took most of the suite's time).
    gc.freeze()
    try:
        os.chdir(cwd or ROOT)
        sys.argv = ["tol", *map(str, args)]
        with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
            try:
                code = main([str(a) for a in args])
            except SystemExit as e:
                code = e.code if isinstance(e.code, int) else (0 if e.code is None else 2)
    finally:
        os.chdir(here)
        sys.argv = argv
        signal.signal(signal.SIGTERM, handler)
        gc.collect()  # the command's databases close, as at the end of a process
        gc.unfreeze()
    return Run(code, out.getvalue(), err.getvalue())


def assert_refused(run: Run, *needles: str) -> None:
    """Exit status 2, one line on stderr that names the problem, no traceback."""
    assert run.code == 2, (run.code, run.err)
    lines = run.err.strip().splitlines()
    assert len(lines) == 1, run.err
    assert "Traceback" not in run.err
    for needle in needles:
        assert needle in lines[0], lines[0]


def tiny_experiment(name: str, seed: int | None = 1, generations: int = 1, size: int = 3,
                    initial: tuple[str, ...] = ("gecko7",),
                    random_modules: tuple[int, int] = (5, 8), budget: int = 6,
                    duration: float = 2.0, switch_after: int = 4, workers: int | None = 1,
                    extra: str = "") -> str:
    """The one way the tests write a tiny experiment file: a few newborns, a few short
    trials each (``seed``/``workers`` None: the line left out, for a study's arms);
    ``extra`` TOML goes at the end."""
    starts = ", ".join(f'"{g}"' for g in initial)
    return (f'name = "{name}"\n' + (f"seed = {seed}\n" if seed is not None else "")
            + f"""generations = {generations}
[population]
size = {size}
offspring = {size}
initial = [{starts}]
random_modules = [{random_modules[0]}, {random_modules[1]}]
[learning]
budget = {budget}
[learning.trial]
duration = {duration}
[learning.bea]
switch_after = {switch_after}
""" + (f"[execution]\nworkers = {workers}\n" if workers is not None else "") + extra)


def one_generation(name: str, seed: int) -> str:
    """A tiny experiment file: three newborns of gecko7 stock, one more generation."""
    return tiny_experiment(name, seed)


# The tests' PostgreSQL database (.ci/run starts a server and sets it; CI refuses to run
# without it, see conftest). Tests take it emptied from the ``postgres`` fixture.
POSTGRES_URL = os.environ.get("TOL_TEST_POSTGRES_URL")
# The xdist group of the tests that share a server (that database, or Ray's ports and
# session folders): they run one after another on one worker (conftest).
SERVERS = "servers"


def empty_postgres(url: str) -> str:
    """Drop every table of the test's PostgreSQL database: each test starts from nothing."""
    from sqlalchemy import create_engine, text

    engine = create_engine(url)
    with engine.begin() as con:
        con.execute(text("DROP SCHEMA public CASCADE"))
        con.execute(text("CREATE SCHEMA public"))
    engine.dispose()
    return url


def leaf_commands(parser: argparse.ArgumentParser, prefix: tuple[str, ...] = ()
                  ) -> Iterator[tuple[str, argparse.ArgumentParser]]:
    """Every command of the parser (``db best``, ...) and its parser."""

    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction):
            for name, sub in action.choices.items():
                nested = any(isinstance(a, argparse._SubParsersAction) for a in sub._actions)
                if nested:
                    yield from leaf_commands(sub, (*prefix, name))
                else:
                    yield " ".join((*prefix, name)), sub
