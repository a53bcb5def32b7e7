"""The ES's step-size gain control on 18-D test functions (1200 evaluations, 8 seeds).

Compares a fixed factor g = 1, shrinking only, and the default rule (shrink on fast
progress, grow after a stall of ``patience`` generations).

    python benchmarks/ea_gain_control.py
"""

from __future__ import annotations

import numpy as np

from tol.learn.base import EAConfig
from tol.learn.learners.ea import EvolutionStrategy

D = 18


def sphere(x: np.ndarray) -> np.ndarray:
    return -np.sum((x - 0.3) ** 2, axis=1)


def rastrigin(x: np.ndarray) -> np.ndarray:
    z = (x - 0.3) * 5
    return -(10 * D + np.sum(z**2 - 10 * np.cos(2 * np.pi * z), axis=1)) / 100


VARIANTS = {"g fixed at 1": EAConfig(grow=1.0, shrink=1.0),
            "shrink only": EAConfig(grow=1.0),
            "default": EAConfig(),
            "patience 5": EAConfig(patience=5)}

for fname, f in (("sphere", sphere), ("rastrigin", rastrigin)):
    for vname, cfg in VARIANTS.items():
        finals = []
        for seed in range(8):
            x0 = np.random.default_rng(seed).random((10, D))
            ea = EvolutionStrategy(D, seed, cfg, population=(x0, f(x0)))
            n = 0
            while n < 1200:
                x = ea.ask()
                ea.tell(x, f(x))
                n += len(x)
            finals.append(ea.best()[1])
        print(f"{fname:<10} {vname:<13} mean best {np.mean(finals):+.4f}")
