"""Learners that fail on purpose, for the fault-tolerance tests (module level: picklable)."""

from __future__ import annotations

import contextlib
import os
import shutil
import signal
import subprocess
import sys
import time
from collections.abc import Iterator
from pathlib import Path

import pytest

from tests.cli import ROOT
from tol.evolution.infancy import InfancyJob, InfancyResult, learn_newborn


def crash_once(job: InfancyJob) -> InfancyResult:
    """Kill the worker process the first time it meets g1-i0 (a crashed worker)."""
    marker = Path(os.environ["TOL_TEST_MARKER"])
    if job.key == "g1-i0" and not marker.exists():
        marker.write_text("crashed")
        os._exit(1)
    return learn_newborn(job)


def always_fails(job: InfancyJob) -> InfancyResult:
    """g1-i1 can never learn (say, its trials always break)."""
    if job.key == "g1-i1":
        raise RuntimeError("the simulator refused this body")
    return learn_newborn(job)


def run_killed(*args: object, after_newborn: str | None = None,
               after_trials: int | None = None, after_conceived: str | None = None) -> int:
    """Run ``tol ARGS`` in a subprocess that SIGKILLs itself at an exact moment: right
    after newborn ``after_newborn`` is stored, or right after the commit that brings the
    learning run to ``after_trials`` trials. Returns the exit status (-SIGKILL)."""
    return run_signalled(*args, after_newborn=after_newborn, after_trials=after_trials,
                         after_conceived=after_conceived).returncode


def run_signalled(*args: object, sig: int = signal.SIGKILL, after_newborn: str | None = None,
                  after_trials: int | None = None, after_conceived: str | None = None,
                  fill: Path | None = None, again: bool = False) -> subprocess.CompletedProcess:
    """As :func:`run_killed`, with any signal; the output is kept. ``after_conceived``
    (asynchronous evolution): right after that newborn's conception is stored. With
    ``fill``, the moment fills the disk instead (a file at ``fill`` takes every free byte)
    and the run goes on into the full disk. With ``again``, the signal goes to the
    command's whole process group (its workers too, as Ctrl-C sends it), and twice more:
    while the run is being marked interrupted, and while Python ends its threads at exit
    (where a second Ctrl-C used to print a traceback)."""
    env = dict(os.environ, MUJOCO_GL=os.environ.get("MUJOCO_GL", "egl"),
               TOL_TEST_KILL_NEWBORN=after_newborn or "",
               TOL_TEST_KILL_CONCEIVED=after_conceived or "",
               TOL_TEST_KILL_TRIALS=str(after_trials or 0), TOL_TEST_SIGNAL=str(int(sig)),
               TOL_TEST_FILL=str(fill or ""), TOL_TEST_AGAIN="1" if again else "")
    code = "import sys; from tests.faults import _main_killed; _main_killed(sys.argv[1:])"
    return subprocess.run([sys.executable, "-c", code, *map(str, args)], cwd=ROOT, env=env,
                          capture_output=True, text=True, timeout=300, start_new_session=again)


def _main_killed(argv: list[str]) -> None:
    """The real ``tol`` main, with its storage wrapped to send itself a signal at the
    moment :func:`run_signalled` asked for (SIGKILL: a hard kill, as by ``kill -9``, no
    clean-up runs)."""
    import tol.evolution.asynchronous as asynchronous
    import tol.evolution.loop as loop
    import tol.learn.store as store
    from tol.cli.main import main

    newborn = os.environ["TOL_TEST_KILL_NEWBORN"]
    conceived = os.environ["TOL_TEST_KILL_CONCEIVED"]
    n_trials = int(os.environ["TOL_TEST_KILL_TRIALS"])
    sig = int(os.environ.get("TOL_TEST_SIGNAL", signal.SIGKILL))

    fill = os.environ["TOL_TEST_FILL"]
    again = bool(os.environ.get("TOL_TEST_AGAIN"))

    def signal_group() -> None:
        os.killpg(os.getpgrp(), sig)

    def strike() -> None:
        if again:
            signal_group()
            return
        if not fill:
            os.kill(os.getpid(), sig)
            return
        with open(fill, "wb", buffering=0) as f:  # every free byte, as a disk filling up
            try:
                while True:
                    f.write(b"\0" * 65536)
            except OSError:
                pass
            try:
                while True:
                    f.write(b"\0")
            except OSError:
                pass

    def then_die(store_fn, key):
        def storing(db, exp_id, born, *rest, **kw):
            stored = store_fn(db, exp_id, born, *rest, **kw)
            if born.key == key:
                strike()
            return stored
        return storing

    loop.store_newborn = then_die(loop.store_newborn, newborn)
    asynchronous.store_arrival = then_die(asynchronous.store_arrival, newborn)
    asynchronous.store_conceived = then_die(asynchronous.store_conceived, conceived)
    run_sink = store.run_sink

    def sink_for(db, run_id):
        sink = run_sink(db, run_id)

        def sink_and_die(rows, opt):
            sink(rows, opt)
            if n_trials and rows[-1].index + 1 >= n_trials:
                strike()

        return sink_and_die

    store.run_sink = sink_for
    if again:
        import threading

        import tol.evolution.store as evolution_store

        def marked(finish):
            def finishing(db, row_id, *rest, **kw):
                if "interrupted" in rest:  # a second Ctrl-C while the run is marked so
                    signal_group()
                return finish(db, row_id, *rest, **kw)
            return finishing

        store.finish_run = marked(store.finish_run)
        loop.finish_experiment = marked(evolution_store.finish_experiment)
        threading._register_atexit(signal_group)  # and a third as Python ends its threads
    sys.exit(main(argv))


def processes_naming(text: object) -> list[int]:
    """The pids of every process whose command line contains ``text`` (a file of a run)."""
    pids = []
    for proc in Path("/proc").iterdir():
        try:
            if proc.name.isdigit() and str(text).encode() in (proc / "cmdline").read_bytes():
                pids.append(int(proc.name))
        except OSError:  # it ended while we looked
            pass
    return pids


def hold_then_learn(folder: str, job: InfancyJob) -> InfancyResult:
    """The first attempt at each newborn leaves its worker's pid in FOLDER/KEY and waits
    for FOLDER/go (meanwhile the test kills workers and nodes); then it learns."""
    marker = Path(folder) / job.key
    if not marker.exists():
        marker.write_text(str(os.getpid()))
        deadline = time.monotonic() + 120
        while not (Path(folder) / "go").exists() and time.monotonic() < deadline:
            time.sleep(0.05)
    return learn_newborn(job)


# mounting, mknod and setuid need root (and mount itself)
AS_ROOT = pytest.mark.skipif(os.geteuid() != 0 or shutil.which("mount") is None,
                             reason="needs root and mount (a tmpfs, mknod, setuid)")


@contextlib.contextmanager
def tmpfs(folder: Path, size: str) -> Iterator[Path]:
    """A small file system of the test's own under ``folder``, unmounted afterwards."""
    mnt = folder / "mnt"
    mnt.mkdir()
    subprocess.run(["mount", "-t", "tmpfs", "-o", f"size={size}", "tmpfs", mnt], check=True)
    try:
        yield mnt
    finally:
        subprocess.run(["umount", "-l", mnt], check=False)
