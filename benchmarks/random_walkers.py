"""Best of 50 random controllers per seed robot: how far forward they get in 60 s.

A sanity check that actuation and friction allow walking (the test suite asserts the
0.3 m floor; this prints the figures the README quotes).

    python benchmarks/random_walkers.py
"""

from __future__ import annotations

import numpy as np

from tol.body import build_body
from tol.genome.io import load_genome
from tol.genome.names import SEED_ROBOTS
from tol.trial.config import TrialConfig
from tol.trial.evaluate import Evaluator

for name in SEED_ROBOTS:
    ev = Evaluator(build_body(load_genome(name)), TrialConfig(), threads=2)
    results = ev.evaluate(np.random.default_rng(2024).random((50, ev.n_params)))
    forward = np.array([r.xy[-1, 1] - r.xy[0, 1] for r in results])
    fitness = np.array([r.value for r in results])
    print(f"{name:<8} best forward {forward.max():.2f} m, median {np.median(forward):+.2f} m, "
          f"best fitness {fitness.max():.3f}, failed {sum(r.failed for r in results)}")
