"""What the ES does after the BEA's switch, beside the ES alone, on a robot.

Runs the BEA and the EA with the same seed through the real learning loop and prints,
every few ES generations: evaluations, best so far, the step-size factor g, the median
step (g x sigma), the population's spread (mean distance to its centroid, in the unit
cube) and the share of children that beat the better of their parents.

    python benchmarks/es_phase.py gecko7 --seed 1 --budget 1500 --switch-after 300
"""

from __future__ import annotations

import argparse
from dataclasses import replace

from threadpoolctl import threadpool_limits

from tol.body import build_body
from tol.core.settings import override
from tol.genome.io import load_genome
from tol.learn.config import RunConfig
from tol.learn.learners.bea import BEA
from tol.learn.loop import make_learner
from tol.trial.evaluate import Evaluator


def trace(robot: str, run: RunConfig) -> list[dict]:
    body = build_body(load_genome(robot))
    ev = Evaluator(body, run.learning.trial, world=run.world)
    opt = make_learner(run, ev.n_params)
    n = 0
    while n < run.learning.budget:
        x = opt.ask()[: run.learning.budget - n]
        opt.tell(x, [r.value for r in ev.evaluate(x)])
        n += len(x)
    es = opt.ea if isinstance(opt, BEA) else opt
    return es.log


def main() -> None:
    p = argparse.ArgumentParser()
    p.add_argument("robot")
    p.add_argument("--seed", type=int, default=1)
    p.add_argument("--budget", type=int, default=1500)
    p.add_argument("--switch-after", type=int, default=300)
    p.add_argument("--set", action="append", default=[], metavar="KEY=VALUE")
    p.add_argument("--every", type=int, default=5, help="print every N generations")
    args = p.parse_args()
    from tol.core.settings import parse_value

    base = override(RunConfig(seed=args.seed), {
        "learning.budget": args.budget, "learning.bea.switch_after": args.switch_after,
        **{k: parse_value(v) for k, v in (s.split("=", 1) for s in args.set)}})
    for learner in ("bea", "ea"):
        run = replace(base, learning=replace(base.learning, learner=learner))
        log = trace(args.robot, run)
        print(f"{args.robot} {learner} seed {args.seed}")
        print("  evals    best      g    step  spread  improved")
        for i, g in enumerate(log):
            if i % args.every == 0 or i == len(log) - 1:
                print(f"  {g['evaluations']:>5} {g['best']:7.3f} {g['g']:6.2f} {g['step']:7.4f}"
                      f" {g['spread']:7.3f}  {g['improved']:8.2f}")


if __name__ == "__main__":
    with threadpool_limits(limits=1):
        main()
