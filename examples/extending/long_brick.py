"""A module kind of your own: a brick twice as long, grown and evolved from Python.

A kind is one ``ModuleKind`` given to ``register_kind`` (with its parts' sizes and
masses where the hardware does not know them); genomes may then use its name, and
random growth and mutation add it in proportion to its ``grow_weight``. Register it
before anything reads a genome that uses it, in every process that does.

    python long_brick.py
"""

import tempfile
from pathlib import Path

from tol.body import build_body
from tol.core.settings import override
from tol.evolution import load_experiment, run_experiment
from tol.genome import add_module, new_genome
from tol.genome.modules import (
    FRONT_SLOT,
    LEFT_SLOT,
    ORIENTATIONS,
    RIGHT_SLOT,
    SLOTS,
    ModuleKind,
    register_kind,
)
from tol.lab.analysis import summary

LONG_BRICK = register_kind(ModuleKind(
    "long_brick", parts=("long_brick",), child_slots=(FRONT_SLOT, LEFT_SLOT, RIGHT_SLOT),
    attach_slots=SLOTS, orientations=ORIENTATIONS, grown_orientations=(0,), grow_weight=0.25,
    new_parts=(("long_brick", (0.082, 0.041, 0.0355), 0.0204),)))

g = new_genome("longlegs")
for slot in (FRONT_SLOT, LEFT_SLOT, RIGHT_SLOT):
    add_module(g, "core", slot, f"h{slot}", "hinge")
    add_module(g, f"h{slot}", FRONT_SLOT, f"l{slot}", "long_brick")
body = build_body(g)
print(f"{body.name}: {len(body.boxes)} boxes, {body.n_hinges} hinges")

folder = tempfile.TemporaryDirectory()
exp = override(load_experiment("quick"), {
    "generations": 1, "population.size": 3, "population.offspring": 3,
    "population.initial": [], "learning.budget": 6, "learning.bea.switch_after": 4,
    "learning.trial.duration": 2.0, "execution.workers": 1,
    "db": str(Path(folder.name) / "long.db")})
db, exp_id = run_experiment(exp)  # on the engine of its [execution], ended with it
with db.session() as s:
    from sqlalchemy import select

    from tol.db.models import Individual

    counts = [c for c in s.scalars(select(Individual.counts)) if c]
longs = sum(c.get("long_brick", 0) for c in counts)
print(f"{len(counts)} individuals stored, {longs} long bricks among them")
print(f"generations: {len(summary(db, exp_id)['generations'])}")
db.engine.dispose()
folder.cleanup()
