"""Mature life: a tiny evolution into a database of its own, then the queries a notebook
would make (per-generation summary, the best individual, its ancestry).

    python examples/evolve.py [DB]     (default: a temporary file)
"""

import sys
import tempfile
from pathlib import Path

from tol.core.settings import override
from tol.evolution import load_experiment, run_experiment
from tol.lab.analysis import best, lineage, summary

folder = tempfile.TemporaryDirectory()
db_file = sys.argv[1] if len(sys.argv) > 1 else str(Path(folder.name) / "example.db")
exp = override(load_experiment("quick"), {  # the shipped example experiment, made tiny
    "generations": 1, "population.size": 3, "population.offspring": 3,
    "population.initial": ["gecko7"], "learning.budget": 6, "learning.bea.switch_after": 4,
    "learning.trial.duration": 2.0, "execution.workers": 1, "db": db_file})
db, exp_id = run_experiment(exp)  # on the engine of its [execution], ended with it

for g in summary(db, exp_id)["generations"]:
    print(f"generation {g['generation']}: best {g['best']:.3f}, mean {g['mean']:.3f}, "
          f"{g['distinct_bodies']} distinct bodies")
champion = best(db, 1, exp_id)[0]
print(f"best: {champion['key']} with fitness {champion['fitness']:.3f}")
tree = lineage(db, champion["key"], exp_id)
print(f"its parents: {[p['key'] for p in tree['parents']]}")
db.engine.dispose()
folder.cleanup()
