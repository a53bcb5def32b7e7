"""The ES's survivor rule and initial step size, measured on the robots with the BEA.

For every robot and seed the BEA's BO phase (the first ``--switch-after`` evaluations)
is run once; each variant (survivors comma or plus, a sigma0) then continues from those
stored trials to ``--budget``, exactly as ``tol learn --resume`` would. Replaying BO's
trials is exact, so a variant gives the same result as a run from scratch with its
settings and seed, at half the cost, and the variants of one seed share their BO phase
(common random numbers). The best fitness of each run, and its best-so-far at every 100
evaluations, go to ``experiments/results/es_study/runs.json``; ``table.md`` has the mean
and the spread over seeds per variant and robot. Runs already stored are not run again,
so the study resumes.

    python benchmarks/es_study.py --budget 600 --switch-after 300 --seeds 1 2 3
"""

from __future__ import annotations

import argparse
import itertools
import json
import time
from pathlib import Path

import numpy as np
from threadpoolctl import threadpool_limits

from tol.body import build_body
from tol.core.settings import from_dict, override, to_dict
from tol.core.writing import write_atomic
from tol.execution.base import ExecutionConfig
from tol.execution.engines import make_executor
from tol.genome.io import load_genome
from tol.genome.names import SEED_ROBOTS
from tol.learn.config import RunConfig, upgrade_stored
from tol.learn.loop import learn

OUT = Path("experiments/results/es_study")
EVERY = 100  # best-so-far checkpoints in each run's curve


def run_to(job: tuple[str, dict, list]) -> dict:
    """Learn ``run`` on ``robot``, continuing from ``history`` (params, fitness)."""
    robot, run, history = job
    cfg = from_dict(RunConfig, run)
    rows: list[tuple[list[float], float]] = []

    def sink(batch, _opt) -> None:
        rows.extend((r.params.tolist(), r.fitness) for r in batch)

    with threadpool_limits(limits=1):
        t = time.perf_counter()
        outcome = learn(build_body(load_genome(robot)), cfg, sink=sink,
                        history=[(np.array(x), y) for x, y in history])
    fitness = np.maximum.accumulate([y for _, y in history] + [y for _, y in rows])
    return {"robot": robot, "config": run, "best": outcome.best_fitness,
            "seconds": time.perf_counter() - t, "trials": history + rows,
            "curve": fitness[EVERY - 1::EVERY].tolist()}


def variant_run(robot: str, seed: int, budget: int, switch: int, survivors: str,
                sigma0: float) -> dict:
    return to_dict(override(RunConfig(seed=seed), {
        "learning.budget": budget, "learning.bea.switch_after": switch,
        "learning.ea.survivors": survivors, "learning.ea.sigma0": sigma0}))


def main() -> None:
    p = argparse.ArgumentParser()
    p.add_argument("--budget", type=int, default=600)
    p.add_argument("--switch-after", type=int, default=300)
    p.add_argument("--seeds", type=int, nargs="+", default=[1, 2, 3])
    p.add_argument("--variants", nargs="+", default=["comma:0.1", "plus:0.1", "plus:0.05",
                                                     "plus:0.02"],
                   help="SURVIVORS:SIGMA0 pairs")
    p.add_argument("--workers", type=int, default=2)
    args = p.parse_args()
    variants = [(s, float(v)) for s, v in (a.split(":") for a in args.variants)]
    done = json.loads((OUT / "runs.json").read_text()) if (OUT / "runs.json").exists() else []
    # the stored settings as today's tree reads them (an older tol wrote some)
    have = {(r["robot"], json.dumps(to_dict(from_dict(RunConfig, upgrade_stored(r["config"]))),
                                    sort_keys=True)) for r in done}
    todo = {}
    for robot, seed, (surv, s0) in itertools.product(SEED_ROBOTS, args.seeds, variants):
        run = variant_run(robot, seed, args.budget, args.switch_after, surv, s0)
        if (robot, json.dumps(run, sort_keys=True)) not in have:
            todo.setdefault((robot, seed), []).append(run)
    print(f"{len(done)} runs stored, {sum(map(len, todo.values()))} to run", flush=True)
    executor = make_executor(ExecutionConfig(workers=args.workers))
    try:
        # Stage 1: one BO phase per robot and seed (a BEA run cut at the switch).
        bo_jobs = [(robot, to_dict(override(from_dict(RunConfig, runs[0]),
                                            {"learning.budget": args.switch_after})), [])
                   for (robot, _), runs in todo.items()]
        stage2 = []
        for i, result in executor.map_unordered(run_to, bo_jobs):
            job = bo_jobs[i]
            if isinstance(result, BaseException):
                print(f"failed: {job[0]} seed {job[1]['seed']}: {result!r}", flush=True)
                continue
            print(f"{job[0]} seed {job[1]['seed']}: BO phase {result['best']:.3f} "
                  f"({result['seconds']:.0f} s)", flush=True)
            stage2 += [(job[0], run, result["trials"])
                       for run in todo[(job[0], job[1]["seed"])]]
        # Stage 2: every variant from its seed's BO phase.
        for _, result in executor.map_unordered(run_to, stage2):
            if isinstance(result, BaseException):
                print(f"failed: {result!r}", flush=True)
                continue
            del result["trials"]
            done.append(result)
            write_atomic(OUT / "runs.json", json.dumps(done, indent=1))
            ea = result["config"]["learning"]["ea"]
            print(f"{result['robot']} seed {result['config']['seed']} {ea['survivors']} "
                  f"sigma0 {ea['sigma0']}: {result['best']:.3f} ({result['seconds']:.0f} s)",
                  flush=True)
    finally:
        executor.close()
    write_atomic(OUT / "table.md", table(done))
    print(table(done))


def table(runs: list[dict]) -> str:
    """Mean and sd of the best per variant and robot; how often the ES phase raised the
    best at the switch by more than 1 %; and the variant's mean rank among the variants of each
    (robot, seed) that ran them all (1 = best)."""
    groups: dict[tuple, dict[str, list[float]]] = {}
    improved: dict[tuple, list[bool]] = {}
    by_seed: dict[tuple, dict[tuple, float]] = {}
    for r in runs:
        lrn = r["config"]["learning"]
        key = (lrn["budget"], lrn["bea"]["switch_after"], lrn["ea"]["survivors"],
               lrn["ea"]["sigma0"])
        groups.setdefault(key, {}).setdefault(r["robot"], []).append(r["best"])
        at_switch = r["curve"][lrn["bea"]["switch_after"] // EVERY - 1]
        improved.setdefault(key, []).append(r["best"] > at_switch + 0.01 * abs(at_switch))
        by_seed.setdefault((lrn["budget"], r["robot"], r["config"]["seed"]), {})[key] = r["best"]
    n_variants = len(groups)
    ranks: dict[tuple, list[int]] = {}
    for scores in by_seed.values():
        if len(scores) < n_variants:
            continue
        order = sorted(scores, key=lambda k: -scores[k])
        for k in scores:
            ranks.setdefault(k, []).append(order.index(k) + 1)
    lines = ["| budget | switch | survivors | sigma0 | " + " | ".join(SEED_ROBOTS)
             + " | ES gained > 1 % after the switch | mean rank |",
             "|---|---|---|---|" + "---|" * len(SEED_ROBOTS) + "---|---|"]
    for key in sorted(groups):
        cells = [f"{np.mean(v):.3f} ± {np.std(v):.3f} (n={len(v)})"
                 if (v := groups[key].get(r)) else "n/a" for r in SEED_ROBOTS]
        rank = f"{np.mean(ranks[key]):.2f}" if key in ranks else "n/a"
        cells += [f"{sum(improved[key])}/{len(improved[key])}", rank]
        lines.append("| " + " | ".join(map(str, key)) + " | " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"


if __name__ == "__main__":
    main()
