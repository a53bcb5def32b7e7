"""Does learning under a faster physics profile find gaits as good? Short BEA runs (budget
``BUDGET``, the ES from ``SWITCH`` on) on each seed robot with seeds 1-3, once under the
default physics and once under the candidate; each run's best controller is then scored
under the default physics, the fitness a user of the default would see. Resumable: one
JSON line per finished run in OUT.

    python benchmarks/fast_physics_learning.py fast OUT.jsonl
"""

from __future__ import annotations

import json
import sys
import time
from pathlib import Path

from tol.body import build_body
from tol.core.settings import override, to_dict
from tol.genome import load_genome
from tol.genome.names import SEED_ROBOTS
from tol.learn import RunConfig, learn
from tol.sim.physics import DEFAULT_PHYSICS, PHYSICS_PROFILES
from tol.trial.config import TrialConfig
from tol.trial.evaluate import Evaluator

BUDGET, SWITCH = 200, 100
SEEDS = (1, 2, 3)


def main(profile: str, out_path: str) -> None:
    out = Path(out_path)
    done = {(r["robot"], r["seed"], r["physics_profile"])
            for r in map(json.loads, out.read_text().splitlines())} if out.exists() else set()
    for name in SEED_ROBOTS:
        body = build_body(load_genome(name))
        for seed in SEEDS:
            for label in ("default", profile):
                if (name, seed, label) in done:
                    continue
                physics = PHYSICS_PROFILES[label]
                run = override(RunConfig(), {"learning.budget": BUDGET,
                                             "learning.bea.switch_after": SWITCH,
                                             "seed": seed})
                run = override(run, {f"learning.trial.physics.{k}": v
                                     for k, v in to_dict(physics).items()})
                t = time.perf_counter()
                outcome = learn(body, run)
                wall = time.perf_counter() - t
                default = Evaluator(body, TrialConfig(physics=DEFAULT_PHYSICS)).evaluate(
                    outcome.best_weights)[0]
                row = {"robot": name, "seed": seed, "physics_profile": label,
                       "best_fitness": outcome.best_fitness,
                       "fitness_under_default": None if default.failed else default.value,
                       "wall_seconds": wall,
                       "load_at_start": Path("/proc/loadavg").read_text().split()[0]}
                with out.open("a") as f:
                    f.write(json.dumps(row) + "\n")
                print(json.dumps(row), flush=True)


if __name__ == "__main__":
    main(*sys.argv[1:3])
