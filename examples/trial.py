"""A genome, its body and one trial: load the paper's spider, build it, and score random
CPG weights for 10 simulated seconds.

    python examples/trial.py
"""

import numpy as np

from tol.body import build_body
from tol.genome import load_genome
from tol.trial import Evaluator, TrialConfig

genome = load_genome("spider9")  # a shipped genome, by name
body = build_body(genome)
print(f"{genome.number_of_nodes()} modules, {len(body.joints)} joints")

evaluator = Evaluator(body, TrialConfig(duration=10.0))
weights = np.random.default_rng(1).random((1, evaluator.n_params))  # one controller
(result,) = evaluator.evaluate(weights)
print(f"fitness {result.value:.3f}, displacement {result.displacement:.3f} m, "
      f"{result.sim_seconds:.0f} s simulated in {result.wall_seconds:.2f} s")
