"""What a 3-D replay page of a 60-s trial costs: the time to replay and record it at
30 frames a second and write the page, and the page's size, for each seed robot (a
random controller, seed 0; one thread).

    python benchmarks/replay_page.py
"""

from __future__ import annotations

import tempfile
import time
from pathlib import Path

import numpy as np

from tol.body import build_body
from tol.brain.brains import resolve_brain
from tol.genome import load_genome
from tol.genome.names import SEED_ROBOTS
from tol.learn.config import RunConfig
from tol.view.page import trial_settings, write_page
from tol.view.record import record_trial

REPEATS = 3
run = RunConfig()
print(f"{'robot':>8} {'frames':>7} {'record (s)':>11} {'write (s)':>10} {'size (MB)':>10}")
with tempfile.TemporaryDirectory() as folder:
    for name in SEED_ROBOTS:
        body = build_body(load_genome(name))
        params = np.random.default_rng(0).random(resolve_brain("cpg").n_params(body))
        records, writes = [], []
        for _ in range(REPEATS):
            t = time.perf_counter()
            rec = record_trial(body, params, run)
            records.append(time.perf_counter() - t)
            t = time.perf_counter()
            page = write_page(Path(folder) / f"{name}.html", rec, trial_settings(run))
            writes.append(time.perf_counter() - t)
        print(f"{name:>8} {rec.frames:>7} {min(records):>11.2f} {min(writes):>10.2f} "
              f"{page.stat().st_size / 1e6:>10.2f}")
