"""Running the real ``tol`` command in a subprocess, as a user would."""

from __future__ import annotations

import json
import os
import subprocess
import sys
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


def tol(*args: str, cwd: Path | None = None, timeout: float = 300) -> Run:
    env = dict(os.environ, MUJOCO_GL=os.environ.get("MUJOCO_GL", "egl"))
    p = subprocess.run([sys.executable, "-m", "tol.cli.main", *map(str, args)],
                       capture_output=True, text=True, cwd=cwd or ROOT, env=env,
                       timeout=timeout)
    return Run(p.returncode, p.stdout, p.stderr)


def assert_refused(run: Run, *needles: str) -> None:
    """Exit status 2, one line on stderr that names the problem, no traceback."""
    assert run.code == 2, (run.code, run.err)
    lines = run.err.strip().splitlines()
    assert len(lines) == 1, run.err
    assert "Traceback" not in run.err
    for needle in needles:
        assert needle in lines[0], lines[0]
