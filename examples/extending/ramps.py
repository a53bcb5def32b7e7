"""A world of your own: ramps across the robot's way, used from Python.

Used as ``world.terrain = "ramps:ramps"``. tol calls ``ramps(spec, seed, **options)``
with the world's ``mujoco.MjSpec`` before any robot is in it, the terrain's seed
(``world.terrain_seed``) and the ``[world.options]`` table; what it adds to
``spec.worldbody`` is the ground. The robot is spawned resting on whatever is under it.

    python ramps.py
"""

import math

import mujoco
import numpy as np


def ramps(spec: mujoco.MjSpec, seed: int, count: int = 3, height: float = 0.03) -> None:
    """``count`` low ridges across the way North, a metre apart, of random tilt."""
    rng = np.random.default_rng(seed)
    for i in range(count):
        tilt = float(rng.uniform(-0.2, 0.2))
        spec.worldbody.add_geom(name=f"ramp{i}", type=mujoco.mjtGeom.mjGEOM_BOX,
                                size=[1.0, 0.15, height / 2], pos=[0.0, 0.6 + i, 0.0],
                                quat=[math.cos(tilt / 2), 0.0, 0.0, math.sin(tilt / 2)],
                                rgba=[0.7, 0.6, 0.4, 1.0])


if __name__ == "__main__":
    from tol.body import build_body
    from tol.core.settings import override
    from tol.genome import load_genome
    from tol.learn import RunConfig, learn

    body = build_body(load_genome("gecko7"))
    run = override(RunConfig(), {"world.terrain": "ramps:ramps", "world.options.count": 4,
                                 "learning.budget": 12, "learning.bea.switch_after": 8,
                                 "learning.trial.duration": 5.0, "seed": 1})
    outcome = learn(body, run)
    print(f"best fitness {outcome.best_fitness:.3f} on {run.world.terrain} after "
          f"{outcome.evaluations} trials")
