"""The search for a faster physics profile, judged on the gaits learning finds.

For each candidate (time step, solver, iterations, line-search iterations, tolerance,
cone), on each seed robot: the time per 60-s trial against the default's, measured
alternately on the same controllers (best of ``REPS``), and the ranking of the 75 learned
gaits that ``tol bench --learned`` ranked (experiments/results/fidelity_learned/bench.json,
whose reference fitness under 0.001-s RK4 is reused, not recomputed) against that
reference: Spearman's rho and the largest change of rank. A candidate qualifies if it is
at least ``SPEEDUP`` times faster on every robot with rho at least ``RHO`` on every robot.

Resumable: each finished candidate is one JSON line of OUT; a rerun skips those. With
``--retime``, the candidates whose ranking holds on every robot are timed again against
the default (``RETIME_REPS`` alternations, best of each) on a machine left alone, and
their speed-ups in OUT replaced by those.

    python benchmarks/fast_physics.py COMPARE.db OUT.jsonl [--retime]
"""

from __future__ import annotations

import json
import sys
import time
from dataclasses import replace
from pathlib import Path

import numpy as np
from scipy.stats import rankdata, spearmanr

from tol.body import build_body
from tol.core.settings import to_dict
from tol.db.session import open_database
from tol.genome import load_genome
from tol.genome.names import SEED_ROBOTS
from tol.lab.bench import learned_controllers
from tol.sim.physics import DEFAULT_PHYSICS, Physics
from tol.trial.config import TrialConfig
from tol.trial.evaluate import Evaluator

ROOT = Path(__file__).resolve().parents[1]
REFERENCE = ROOT / "experiments" / "results" / "fidelity_learned" / "bench.json"
SPEEDUP, RHO = 1.5, 0.95  # what the issue asks of a fast profile
TIMED = 8  # controllers timed per robot and candidate
REPS = 2
RETIME_REPS = 3
RETIME_FROM = 1.2  # a first speed-up below this cannot be 1.5 once measured quietly

# Time steps that divide the 0.05-s control period, then the solver's effort at each.
CANDIDATES = [
    *(replace(DEFAULT_PHYSICS, timestep=dt) for dt in (0.003125, 0.005, 0.00625, 0.01)),
    *(replace(DEFAULT_PHYSICS, iterations=i, ls_iterations=ls)
      for i, ls in ((10, 10), (5, 5), (3, 3), (2, 2), (1, 3))),
    # 12 steps per control period: between 0.003125 (16) and 0.005 (10)
    replace(DEFAULT_PHYSICS, timestep=1 / 240),
    *(replace(DEFAULT_PHYSICS, timestep=1 / 240, iterations=i, ls_iterations=ls)
      for i, ls in ((5, 5), (3, 3))),
    *(replace(DEFAULT_PHYSICS, timestep=0.005, iterations=i, ls_iterations=ls)
      for i, ls in ((5, 5), (3, 3))),
    *(replace(DEFAULT_PHYSICS, timestep=0.003125, iterations=i, ls_iterations=ls)
      for i, ls in ((5, 5), (3, 3))),
    replace(DEFAULT_PHYSICS, timestep=1 / 240, tolerance=1e-5),
    replace(DEFAULT_PHYSICS, tolerance=1e-5),
    replace(DEFAULT_PHYSICS, solver="CG"),
    replace(DEFAULT_PHYSICS, solver="PGS"),
    replace(DEFAULT_PHYSICS, cone="elliptic"),
]


def seconds_per_trial(body, physics: Physics, params: np.ndarray) -> float:
    evaluator = Evaluator(body, TrialConfig(physics=physics))
    evaluator.evaluate(params[:1])  # warm: compiled, caches touched
    best = np.inf
    for _ in range(REPS):
        t = time.perf_counter()
        evaluator.evaluate(params)
        best = min(best, (time.perf_counter() - t) / len(params))
    return best


def main(db_path: str, out_path: str) -> None:
    reference = json.loads(REFERENCE.read_text())["robots"]
    db = open_database(db_path, create=False)
    bodies = {name: build_body(load_genome(name)) for name in SEED_ROBOTS}
    gaits = {name: learned_controllers(db, body) for name, body in bodies.items()}
    for name, body in bodies.items():  # the gaits the reference ranked, in its order
        stored = reference[name]["fidelity_learned"]["fitness_default"]
        now = [r.value for r in Evaluator(body, TrialConfig()).evaluate(gaits[name][:3])]
        assert now == stored[:3], f"{name}: not the gaits the reference ranked"
    out = Path(out_path)
    done = {json.dumps(json.loads(line)["physics"], sort_keys=True)
            for line in out.read_text().splitlines()} if out.exists() else set()
    for physics in CANDIDATES:
        key = json.dumps(to_dict(physics), sort_keys=True)
        if key in done:
            continue
        row = {"physics": to_dict(physics), "robots": {},
               "load_at_start": Path("/proc/loadavg").read_text().split()[0]}
        for name, body in bodies.items():
            fine = np.array(reference[name]["fidelity_learned"]["fitness_reference"])
            timed = gaits[name][:TIMED]
            default = seconds_per_trial(body, DEFAULT_PHYSICS, timed)
            candidate = seconds_per_trial(body, physics, timed)
            results = Evaluator(body, TrialConfig(physics=physics)).evaluate(gaits[name])
            fast = np.array([np.nan if r.failed else r.value for r in results])
            ok = np.isfinite(fast)
            row["robots"][name] = {
                "seconds_default": default, "seconds": candidate, "speedup": default / candidate,
                "spearman": float(spearmanr(fast[ok], fine[ok]).statistic),
                "largest_rank_change": int(np.abs(rankdata(fast[ok]) - rankdata(fine[ok])).max()),
                "failed": int((~ok).sum()), "gaits": len(fast)}
        rows = row["robots"].values()
        row["qualifies"] = all(r["speedup"] >= SPEEDUP and r["spearman"] >= RHO
                               and r["failed"] == 0 for r in rows)
        with out.open("a") as f:
            f.write(json.dumps(row) + "\n")
        print(json.dumps({k: row["physics"][k] for k in ("timestep", "solver", "iterations",
                                                            "ls_iterations", "tolerance", "cone")}),
              " ".join(f"{n} x{r['speedup']:.2f} rho {r['spearman']:.3f}"
                       for n, r in row["robots"].items()), "QUALIFIES" if row["qualifies"] else "",
              flush=True)


def retime(db_path: str, out_path: str) -> None:
    db = open_database(db_path, create=False)
    bodies = {name: build_body(load_genome(name)) for name in SEED_ROBOTS}
    timed = {name: learned_controllers(db, body)[:TIMED] for name, body in bodies.items()}
    out = Path(out_path)
    rows = [json.loads(line) for line in out.read_text().splitlines()]
    for row in rows:
        robots = row["robots"].values()
        if not all(r["spearman"] >= RHO and r["failed"] == 0 for r in robots) or \
                min(r["speedup"] for r in robots) < RETIME_FROM:
            continue
        physics = Physics(**row["physics"])
        for name, body in bodies.items():
            default = min(seconds_per_trial(body, DEFAULT_PHYSICS, timed[name])
                          for _ in range(RETIME_REPS))
            candidate = min(seconds_per_trial(body, physics, timed[name])
                            for _ in range(RETIME_REPS))
            row["robots"][name].update(seconds_default=default, seconds=candidate,
                                       speedup=default / candidate, retimed=True)
        row["qualifies"] = all(r["speedup"] >= SPEEDUP and r["spearman"] >= RHO
                               and r["failed"] == 0 for r in row["robots"].values())
        row["load_at_retime"] = Path("/proc/loadavg").read_text().split()[0]
        print(row["physics"]["timestep"], row["physics"]["iterations"],
              {n: round(r["speedup"], 2) for n, r in row["robots"].items()}, flush=True)
    out.write_text("".join(json.dumps(r) + "\n" for r in rows))


if __name__ == "__main__":
    (retime if "--retime" in sys.argv else main)(*sys.argv[1:3])
