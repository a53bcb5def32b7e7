"""Why the BEA's ES phase stalls after the switch, on 18-D test functions.

The BEA hands the ES a population of K-means seeds taken from BO's best samples: good
and spread over several basins. With 'comma' survivors (the elite plus nine children,
the paper's ES) the nine other seeds are gone after one generation, replaced by
children that are mostly arithmetic blends of seeds from different basins; with 'plus'
survivors (mu + lambda) a seed stays until a child beats it. This script runs the BEA
(BO for ``SWITCH`` evaluations, then the ES) and the ES alone with both survivor rules
and prints, per rule, the mean best over seeds and what the ES did in its first
generations after the switch: the share of children better than their better parent,
the population's spread and the step size.

    python benchmarks/es_survivors.py            # about 2 minutes on one core
"""

from __future__ import annotations

import numpy as np
from threadpoolctl import threadpool_limits

from tol.learn.base import BEAConfig, BOConfig, EAConfig
from tol.learn.learners.bea import BEA
from tol.learn.learners.ea import EvolutionStrategy

D, BUDGET, SWITCH, SEEDS = 18, 600, 150, range(6)


def sphere(x: np.ndarray) -> np.ndarray:
    return -np.sum((x - 0.3) ** 2, axis=1)


def rastrigin(x: np.ndarray) -> np.ndarray:
    z = (x - 0.3) * 5
    return -(10 * D + np.sum(z**2 - 10 * np.cos(2 * np.pi * z), axis=1)) / 100


CENTRES = np.random.default_rng(99).random((6, D))
HEIGHTS = np.linspace(1.0, 0.5, len(CENTRES))


def basins(x: np.ndarray) -> np.ndarray:
    """Six Gaussian hills of different heights: several good basins, one best."""
    d2 = ((x[:, None, :] - CENTRES[None]) ** 2).sum(axis=2)
    return (HEIGHTS * np.exp(-d2 / 0.5)).max(axis=1)


def run(opt, f) -> tuple[float, list[dict]]:
    n = 0
    while n < BUDGET:
        x = opt.ask()[: BUDGET - n]
        opt.tell(x, f(x))
        n += len(x)
    es = opt.ea if isinstance(opt, BEA) else opt
    return opt.best()[1], es.log


def main() -> None:
    bo = BOConfig(candidates=500)
    print(f"{D}-D, {BUDGET} evaluations, BEA switching after {SWITCH}, {len(SEEDS)} seeds")
    print("function   learner survivors  mean best   improved  spread  step  (ES gens 1-5)")
    for fname, f in (("sphere", sphere), ("rastrigin", rastrigin), ("basins", basins)):
        for learner in ("bea", "ea"):
            for survivors in ("comma", "plus"):
                ea = EAConfig(survivors=survivors)
                finals, early = [], []
                for seed in SEEDS:
                    opt = BEA(D, seed, BEAConfig(switch_after=SWITCH), bo, ea) \
                        if learner == "bea" else EvolutionStrategy(D, seed, ea)
                    best, log = run(opt, f)
                    finals.append(best)
                    early += log[1:6]
                imp = np.nanmean([g["improved"] for g in early])
                spread = np.mean([g["spread"] for g in early])
                step = np.mean([g["step"] for g in early])
                print(f"{fname:<10} {learner:<7} {survivors:<9} {np.mean(finals):+9.4f}"
                      f"   {imp:8.2f}  {spread:6.3f}  {step:.3f}")


if __name__ == "__main__":
    with threadpool_limits(limits=1):
        main()
