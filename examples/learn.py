"""Infancy: the BEA learns a gait for gecko7 (a small budget here; the paper used 1500
evaluations of 60 s), without a database.

    python examples/learn.py
"""

from tol.body import build_body
from tol.core.settings import override
from tol.genome import load_genome
from tol.learn import RunConfig, learn

body = build_body(load_genome("gecko7"))
run = override(RunConfig(), {"learning.budget": 20, "learning.bea.switch_after": 12,
                             "learning.trial.duration": 5.0, "seed": 3})
outcome = learn(body, run)
print(f"best fitness {outcome.best_fitness:.3f} after {outcome.evaluations} trials "
      f"(switched to the ES after {outcome.record['switch_at']}) in "
      f"{outcome.wall_seconds:.1f} s")
