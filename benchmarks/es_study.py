"""The ES's survivor rule and initial step size, measured on the robots with the BEA.

Runs the BEA (``--budget`` evaluations, switch after ``--switch-after``) for every robot,
seed and variant (survivors comma or plus, sigma0 values) as jobs on the project's
executor, and writes the best fitness of each run, a table of means per variant and
robot, to ``experiments/results/es_study/`` (``runs.json``, ``table.md``). Runs already
in ``runs.json`` with the same settings are not run again, so the study resumes.

    python benchmarks/es_study.py --budget 600 --switch-after 300 --seeds 1 2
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
from tol.config import override, to_dict
from tol.evolution.executor import ExecutionConfig, make_executor
from tol.files import write_atomic
from tol.genome.io import SEED_ROBOTS, find_genome, load_genome
from tol.learn.config import RunConfig
from tol.learn.loop import learn

OUT = Path("experiments/results/es_study")


def one_run(job: tuple[str, dict]) -> dict:
    robot, run = job
    with threadpool_limits(limits=1):
        from tol.config import from_dict

        cfg = from_dict(RunConfig, run)
        t = time.perf_counter()
        outcome = learn(build_body(load_genome(find_genome(robot))), cfg)
    return {"robot": robot, "config": run, "best": outcome.best_fitness,
            "seconds": time.perf_counter() - t}


def main() -> None:
    p = argparse.ArgumentParser()
    p.add_argument("--budget", type=int, default=600)
    p.add_argument("--switch-after", type=int, default=300)
    p.add_argument("--seeds", type=int, nargs="+", default=[1, 2])
    p.add_argument("--sigma0", type=float, nargs="+", default=[0.1, 0.05])
    p.add_argument("--survivors", nargs="+", default=["comma", "plus"])
    p.add_argument("--workers", type=int, default=2)
    args = p.parse_args()
    done = json.loads((OUT / "runs.json").read_text()) if (OUT / "runs.json").exists() else []
    have = {(r["robot"], json.dumps(r["config"], sort_keys=True)) for r in done}
    jobs = []
    for robot, seed, surv, s0 in itertools.product(SEED_ROBOTS, args.seeds, args.survivors,
                                                   args.sigma0):
        run = to_dict(override(RunConfig(seed=seed), {
            "learning.budget": args.budget, "learning.bea.switch_after": args.switch_after,
            "learning.ea.survivors": surv, "learning.ea.sigma0": s0}))
        if (robot, json.dumps(run, sort_keys=True)) not in have:
            jobs.append((robot, run))
    print(f"{len(done)} runs stored, {len(jobs)} to run", flush=True)
    executor = make_executor(ExecutionConfig(workers=args.workers))
    try:
        for _, result in executor.map_unordered(one_run, jobs):
            if isinstance(result, BaseException):
                print(f"failed: {result!r}", flush=True)
                continue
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
    groups: dict[tuple, dict[str, list[float]]] = {}
    for r in runs:
        lrn = r["config"]["learning"]
        key = (lrn["budget"], lrn["bea"]["switch_after"], lrn["ea"]["survivors"],
               lrn["ea"]["sigma0"])
        groups.setdefault(key, {}).setdefault(r["robot"], []).append(r["best"])
    lines = ["| budget | switch | survivors | sigma0 | " + " | ".join(SEED_ROBOTS) + " |",
             "|---|---|---|---|" + "---|" * len(SEED_ROBOTS)]
    for key in sorted(groups):
        cells = [f"{np.mean(v):.3f} (n={len(v)})" if (v := groups[key].get(r)) else "n/a"
                 for r in SEED_ROBOTS]
        lines.append("| " + " | ".join(map(str, key)) + " | " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"


if __name__ == "__main__":
    main()
