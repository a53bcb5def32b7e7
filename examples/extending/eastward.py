"""A task of your own: walk East, whatever the robot's heading.

Used as ``world.task = "eastward:east"``. tol calls ``east(trajectory)`` with the core's
positions, an (n, 3) array in metres in the robot's starting frame (the start at the
origin, x East, y North, z up), one row per controller step; it returns the fitness,
or a dict with ``fitness`` and other named parts, which are stored with every trial.

    tol evolve eastward.toml
"""

import numpy as np


def east(trajectory: np.ndarray) -> dict:
    x, y = trajectory[-1, 0], trajectory[-1, 1]
    return {"fitness": float(x), "drift": float(abs(y))}
