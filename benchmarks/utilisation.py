"""How busy the workers are: generational vs asynchronous evolution, local and Ray.

One small experiment (random bodies of 3 to 25 modules, so that newborns differ in cost) is run
in each mode on each engine with 2 workers; every job records when it started and ended
in its worker. Utilisation = time spent in jobs / (workers x the time from the first
newborn after generation 0 to the last). Generational runs wait for the slowest newborn
of every generation; asynchronous ones conceive a child whenever a worker frees up.

Then the Ray engine alone: its overhead per job (submission to start in the worker, and
the end of the job to the driver holding its result) over no-op jobs, and the throughput
of 1 and 2 workers on equal learning jobs.

    python benchmarks/utilisation.py            # about 4 minutes on 2 cores
    python benchmarks/utilisation.py --json
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import tempfile
import time
from pathlib import Path

from tol.core.settings import from_dict, override
from tol.db.session import open_database
from tol.evolution.births import initial_newborns, job_of
from tol.evolution.experiment import ExperimentConfig
from tol.evolution.infancy import InfancyJob, InfancyResult, learn_newborn
from tol.evolution.loop import evolve
from tol.execution.base import ExecutionConfig
from tol.execution.engines import make_executor

TIMES = "TOL_BENCH_TIMES"  # the folder where each job leaves its (start, end)
EXPERIMENT = {
    "name": "utilisation", "seed": 3, "generations": 3,
    "population": {"size": 6, "offspring": 6, "initial": [], "random_modules": [3, 25]},
    "reproduction": {"max_modules": 25},
    "learning": {"budget": 12, "trial": {"duration": 20.0}, "bea": {"switch_after": 8}},
}


def timed_learner(job: InfancyJob) -> InfancyResult:
    """learn_newborn, leaving the job's wall-clock start and end in $TOL_BENCH_TIMES."""
    start = time.time()
    result = learn_newborn(job)
    end = time.time()
    folder = Path(os.environ[TIMES])
    (folder / f"{job.key}-{os.getpid()}-{start:.6f}").write_text(f"{start} {end}")
    return result


def job_times(folder: Path) -> list[tuple[str, float, float]]:
    out = []
    for f in folder.iterdir():
        start, end = map(float, f.read_text().split())
        out.append((f.name.split("-")[0] + "-" + f.name.split("-")[1], start, end))
    return out


def utilisation(engine: str, mode: str, workers: int, tmp: Path) -> dict:
    exp = override(from_dict(ExperimentConfig, EXPERIMENT), {
        "selection.mode": mode, "db": str(tmp / f"{engine}-{mode}.db"),
        "execution.engine": engine, "execution.workers": workers})
    folder = tmp / f"times-{engine}-{mode}"
    folder.mkdir()
    os.environ[TIMES] = str(folder)
    executor = make_executor(exp.execution)
    try:
        evolve(exp, open_database(exp.database), executor, log=lambda m: None,
               learner=timed_learner)
    finally:
        executor.close()
    later = [(s, e) for key, s, e in job_times(folder) if not key.startswith("g0")]
    first, last = min(s for s, _ in later), max(e for _, e in later)
    busy = sum(e - s for s, e in later)
    costs = sorted(e - s for s, e in later)
    return {"engine": engine, "mode": mode, "workers": workers, "newborns": len(later),
            "seconds": last - first, "utilisation": busy / (workers * (last - first)),
            "cost_spread": costs[-1] / costs[0]}


def noop(job: float) -> tuple[float, float]:
    """Returns when it ran (the submission time passes through)."""
    return job, time.time()


def ray_overhead(jobs: int = 200) -> dict:
    """Per no-op job on a local Ray with 1 worker: submission -> start, end -> driver."""
    from tol.execution.ray_engine import RayExecutor

    executor = RayExecutor(workers=1)
    try:
        list(executor.map_unordered(noop, [0.0] * 5))  # workers up, the function exported
        to_start, to_driver = [], []

        def submissions():
            for _ in range(jobs):
                yield time.time()

        for _, (submitted, ran) in executor.map_unordered(noop, submissions()):
            to_start.append(ran - submitted)
            to_driver.append(time.time() - ran)
    finally:
        executor.close()
    return {"jobs": jobs, "submit_to_start_ms": 1000 * statistics.median(to_start),
            "end_to_driver_ms": 1000 * statistics.median(to_driver)}


def ray_throughput(jobs: int = 8) -> dict:
    """Equal learning jobs (the first newborn, again and again) with 1 and 2 Ray workers."""
    exp = from_dict(ExperimentConfig, EXPERIMENT)
    job = job_of(exp, initial_newborns(exp)[0])
    rates = {}
    for workers in (1, 2):
        executor = make_executor(ExecutionConfig(engine="ray", workers=workers))
        try:
            list(executor.map_unordered(learn_newborn, [job] * workers))  # warm up
            t = time.perf_counter()
            list(executor.map_unordered(learn_newborn, [job] * jobs))
            rates[workers] = jobs / (time.perf_counter() - t)
        finally:
            executor.close()
    return {"jobs": jobs, "per_second_1": rates[1], "per_second_2": rates[2],
            "ratio": rates[2] / rates[1]}


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--json", action="store_true")
    p.add_argument("--engines", nargs="+", default=["local", "ray"])
    args = p.parse_args()
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        for engine in args.engines:
            for mode in ("generational", "asynchronous"):
                rows.append(utilisation(engine, mode, 2, Path(tmp)))
    out = {"utilisation": rows}
    if "ray" in args.engines:
        out["ray_overhead"] = ray_overhead()
        out["ray_throughput"] = ray_throughput()
    if args.json:
        print(json.dumps(out, indent=2))
        return
    print("engine  mode          newborns  seconds  busy   cost max/min")
    for r in rows:
        print(f"{r['engine']:<7} {r['mode']:<13} {r['newborns']:>8} {r['seconds']:>8.1f}"
              f"  {100 * r['utilisation']:>4.1f}%  {r['cost_spread']:.1f}x")
    if "ray_overhead" in out:
        o, t = out["ray_overhead"], out["ray_throughput"]
        print(f"Ray per job: submission to start {o['submit_to_start_ms']:.1f} ms, end to "
              f"driver {o['end_to_driver_ms']:.1f} ms (medians of {o['jobs']} no-op jobs)")
        print(f"Ray throughput: {t['per_second_1']:.3f} jobs/s with 1 worker, "
              f"{t['per_second_2']:.3f} with 2: {t['ratio']:.2f}x")


if __name__ == "__main__":
    main()
