"""Learners that fail on purpose, for the fault-tolerance tests (module level: picklable)."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
from pathlib import Path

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
               after_trials: int | None = None) -> int:
    """Run ``tol ARGS`` in a subprocess that SIGKILLs itself at an exact moment: right
    after newborn ``after_newborn`` is stored, or right after the commit that brings the
    learning run to ``after_trials`` trials. Returns the exit status (-SIGKILL)."""
    return run_signalled(*args, after_newborn=after_newborn,
                         after_trials=after_trials).returncode


def run_signalled(*args: object, sig: int = signal.SIGKILL, after_newborn: str | None = None,
                  after_trials: int | None = None) -> subprocess.CompletedProcess:
    """As :func:`run_killed`, with any signal; the output is kept."""
    env = dict(os.environ, MUJOCO_GL=os.environ.get("MUJOCO_GL", "egl"),
               TOL_TEST_KILL_NEWBORN=after_newborn or "",
               TOL_TEST_KILL_TRIALS=str(after_trials or 0), TOL_TEST_SIGNAL=str(int(sig)))
    code = "import sys; from tests.faults import _main_killed; _main_killed(sys.argv[1:])"
    return subprocess.run([sys.executable, "-c", code, *map(str, args)], cwd=ROOT, env=env,
                          capture_output=True, text=True, timeout=300)


def _main_killed(argv: list[str]) -> None:
    """The real ``tol`` main, with its storage wrapped to send itself a signal at the
    moment :func:`run_signalled` asked for (SIGKILL: a hard kill, as by ``kill -9``, no
    clean-up runs)."""
    import tol.evolution.loop as loop
    import tol.learn.store as store
    from tol.cli.main import main

    newborn = os.environ["TOL_TEST_KILL_NEWBORN"]
    n_trials = int(os.environ["TOL_TEST_KILL_TRIALS"])
    sig = int(os.environ.get("TOL_TEST_SIGNAL", signal.SIGKILL))
    store_newborn, run_sink = loop.store_newborn, store.run_sink

    def storing(db, exp_id, born, *rest, **kw):
        stored = store_newborn(db, exp_id, born, *rest, **kw)
        if born.key == newborn:
            os.kill(os.getpid(), sig)
        return stored

    def sink_for(db, run_id):
        sink = run_sink(db, run_id)

        def sink_and_die(rows, opt):
            sink(rows, opt)
            if n_trials and rows[-1].index + 1 >= n_trials:
                os.kill(os.getpid(), sig)

        return sink_and_die

    loop.store_newborn, store.run_sink = storing, sink_for
    sys.exit(main(argv))
