"""The paper's comparison: BEA against BO and the EA, on several robots and seeds.

Every (robot, algorithm, seed) is a stored learning run; runs already completed with
the same configuration are reused, so an interrupted comparison continues where it
stopped. The report is a table (Markdown and CSV) of the best fitness of BEA relative
to BO and to the EA and of the compute time of BEA relative to them, and one figure per
robot of the best fitness against evaluations (mean and a band of two standard
deviations, the switch point marked).
"""

from __future__ import annotations

import csv
import io
import json
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from sqlalchemy import select

from tol.body.layout import build_body
from tol.config import check, check_seed, load_toml, positive
from tol.db.models import LearningRun, TrialRecord
from tol.db.session import open_database
from tol.errors import InputError
from tol.files import atomic_path, write_atomic
from tol.genome.io import find_genome, load_genome
from tol.learn.bea import BEAConfig
from tol.learn.loop import ALGORITHMS, LearnConfig
from tol.learn.store import continue_run, create_run
from tol.trial.config import TrialConfig

SCHEMA = {"compare": {
    "robots": list, "algorithms": list, "seeds": list, "budget": int, "duration": float,
    "switch_after": int, "workers": int, "db": str, "output": str, "name": str,
}}


@dataclass(frozen=True)
class Comparison:
    name: str
    robots: tuple[str, ...]
    algorithms: tuple[str, ...]
    seeds: tuple[int, ...]
    budget: int
    duration: float
    switch_after: int
    workers: int
    db: str
    output: Path

    def config(self, algorithm: str, seed: int) -> LearnConfig:
        return LearnConfig(algorithm, self.budget, seed, TrialConfig(duration=self.duration),
                           BEAConfig(switch_after=self.switch_after))


def load_comparison(path: str | Path) -> Comparison:
    data = check(load_toml(path), SCHEMA)
    if "compare" not in data:
        raise InputError(f"{path}: needs a [compare] table")
    c = data["compare"]
    robots = tuple(c.get("robots", ["spider9", "gecko7", "babyA"]))
    algorithms = tuple(c.get("algorithms", list(ALGORITHMS)))
    seeds = tuple(c.get("seeds", [1, 2, 3]))
    for a in algorithms:
        if a not in ALGORITHMS:
            raise InputError(f"compare.algorithms: unknown algorithm {a!r}")
    if not all(isinstance(s, int) and not isinstance(s, bool) for s in seeds) or not seeds:
        raise InputError("compare.seeds: expected a non-empty list of integers")
    for s in seeds:
        check_seed("compare.seeds", s)
    for r in robots:
        if not isinstance(r, str):
            raise InputError(f"compare.robots: expected genome names or files, got {r!r}")
        build_body(load_genome(find_genome(r)))
    cmp = Comparison(
        name=c.get("name", Path(path).stem), robots=robots, algorithms=algorithms, seeds=seeds,
        budget=c.get("budget", 1500), duration=float(c.get("duration", 60.0)),
        switch_after=c.get("switch_after", 300), workers=c.get("workers", 2),
        db=c.get("db", "database/compare.db"),
        output=Path(c.get("output", f"experiments/results/{Path(path).stem}")))
    for key in ("budget", "duration", "switch_after", "workers"):
        positive(f"compare.{key}", getattr(cmp, key))
    return cmp


def _job(args: tuple[str, int]) -> int:
    """One learning run in a worker process; it writes its own trials (SQLite WAL)."""
    db_url, run_id = args
    continue_run(open_database(db_url), run_id, workers=1)
    return run_id


def run_comparison(cmp: Comparison, log=print) -> dict[tuple[str, str, int], int]:
    """Run what is missing; returns the run id of every (robot, algorithm, seed)."""
    db = open_database(cmp.db)
    done = completed_runs(db, cmp)
    unfinished = completed_runs(db, cmp, status=("running", "interrupted", "failed"))
    todo, labels, resumed = [], [], 0
    # BO runs are the longest: start them first so the pool drains evenly
    for algorithm in sorted(cmp.algorithms, key=["bo", "bea", "ea"].index):
        for robot in cmp.robots:
            genome = load_genome(find_genome(robot))
            for seed in cmp.seeds:
                key = (genome.graph.get("name", robot), algorithm, seed)
                if key in done:
                    continue
                if key in unfinished:  # killed before: go on from its stored trials
                    run_id = unfinished[key]
                    resumed += 1
                else:  # created here, so only the main process adds genomes and runs
                    run_id = create_run(db, genome, cmp.config(algorithm, seed))
                todo.append((db.url, run_id))
                labels.append(f"{robot} {algorithm} seed {seed}")
    log(f"{len(done)} runs stored, {len(todo)} to run ({resumed} resumed) with "
        f"{cmp.workers} workers")
    if todo:
        with ProcessPoolExecutor(max_workers=cmp.workers) as pool:
            for label, run_id in zip(labels, pool.map(_job, todo), strict=True):
                log(f"  run {run_id}: {label} done")
    return completed_runs(db, cmp)


def completed_runs(db, cmp: Comparison, status: tuple[str, ...] = ("done",)
                   ) -> dict[tuple[str, str, int], int]:
    """The comparison's stored runs with one of these statuses, by (robot, algorithm, seed)."""
    robots = {load_genome(find_genome(r)).graph.get("name", r) for r in cmp.robots}
    out = {}
    with db.session() as s:
        rows = s.scalars(select(LearningRun).where(LearningRun.status.in_(status))
                         .order_by(LearningRun.id))
        for run in rows:
            if run.robot not in robots or run.algorithm not in cmp.algorithms \
                    or run.seed not in cmp.seeds:
                continue
            want = json.loads(json.dumps(cmp.config(run.algorithm, run.seed).to_dict()))
            if run.config == want:
                out.setdefault((run.robot, run.algorithm, run.seed), run.id)
    return out


def curves(db, run_ids: list[int], budget: int) -> np.ndarray:
    """Best fitness so far after each evaluation, one row per run."""
    rows = []
    with db.session() as s:
        for rid in run_ids:
            f = s.scalars(select(TrialRecord.fitness).where(TrialRecord.run_id == rid)
                          .order_by(TrialRecord.index)).all()
            rows.append(np.maximum.accumulate(np.array(f[:budget], dtype=float)))
    return np.array(rows)


def report(cmp: Comparison, runs: dict[tuple[str, str, int], int]) -> dict[str, Any]:
    """Write the table (Markdown, CSV) and the figures; returns the numbers."""
    db = open_database(cmp.db)
    cmp.output.mkdir(parents=True, exist_ok=True)
    stats: dict[str, Any] = {}
    with db.session() as s:
        meta = {r.id: r for r in s.scalars(select(LearningRun).where(
            LearningRun.id.in_(list(runs.values()))))}
    order = [load_genome(find_genome(x)).graph.get("name", x) for x in cmp.robots]
    robot_names = sorted({k[0] for k in runs}, key=order.index)
    for robot in robot_names:
        stats[robot] = {}
        for algo in cmp.algorithms:
            ids = [runs[(robot, algo, s)] for s in cmp.seeds if (robot, algo, s) in runs]
            if not ids:
                continue
            best = [meta[i].best_fitness for i in ids]
            cost = [meta[i].optimizer_seconds + meta[i].simulation_seconds for i in ids]
            opt = [meta[i].optimizer_seconds for i in ids]
            stats[robot][algo] = {
                "runs": len(ids), "best_mean": float(np.mean(best)),
                "best_std": float(np.std(best)), "seconds_mean": float(np.mean(cost)),
                "optimizer_seconds_mean": float(np.mean(opt)),
                "switch_at": [meta[i].switch_at for i in ids if meta[i].switch_at],
                "curve": curves(db, ids, cmp.budget)}
    rows = _table_rows(stats)
    _write_table(cmp, rows)
    for robot, per_algo in stats.items():
        _figure(cmp, robot, per_algo)
    return {"rows": rows, "output": str(cmp.output)}


def _ratio(a: float, b: float) -> float | None:
    return a / b if b not in (0, 0.0) else None


def _table_rows(stats: dict[str, Any]) -> list[dict[str, Any]]:
    rows = []
    for robot, per in stats.items():
        row: dict[str, Any] = {"robot": robot}
        for algo, st in per.items():
            row[f"{algo}_best"] = st["best_mean"]
            row[f"{algo}_best_std"] = st["best_std"]
            row[f"{algo}_seconds"] = st["seconds_mean"]
            row[f"{algo}_optimizer_seconds"] = st["optimizer_seconds_mean"]
            row[f"{algo}_runs"] = st["runs"]
        if "bea" in per:
            for other in ("bo", "ea"):
                if other in per:
                    row[f"fitness_bea_over_{other}"] = _ratio(per["bea"]["best_mean"],
                                                              per[other]["best_mean"])
                    row[f"time_bea_over_{other}"] = _ratio(per["bea"]["seconds_mean"],
                                                           per[other]["seconds_mean"])
        rows.append(row)
    return rows


def _fmt(v: Any) -> str:
    if v is None:
        return "n/a"
    return f"{v:.3f}" if isinstance(v, float) else str(v)


def _write_table(cmp: Comparison, rows: list[dict[str, Any]]) -> None:
    keys = sorted({k for r in rows for k in r if k != "robot"})
    buf = io.StringIO()
    w = csv.DictWriter(buf, fieldnames=["robot", *keys])
    w.writeheader()
    w.writerows(rows)
    write_atomic(cmp.output / "table.csv", buf.getvalue())
    lines = [f"# {cmp.name}: BEA vs BO vs EA",
             "",
             f"{len(cmp.seeds)} seeds, {cmp.budget} evaluations of {cmp.duration:g} s; BEA "
             f"switches after {cmp.switch_after}. Fitness: mean (sd) of each run's best; time: "
             "mean simulation + optimiser seconds per run.",
             "",
             "| robot | BEA fitness | BO fitness | EA fitness | BEA/BO fitness | BEA/EA fitness "
             "| BEA time (s) | BO time (s) | EA time (s) | BEA/BO time | BEA/EA time |",
             "|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        lines.append("| " + " | ".join([
            r["robot"], _fitness_cell(r, "bea"), _fitness_cell(r, "bo"), _fitness_cell(r, "ea"),
            _fmt(r.get("fitness_bea_over_bo")), _fmt(r.get("fitness_bea_over_ea")),
            _fmt(r.get("bea_seconds")), _fmt(r.get("bo_seconds")), _fmt(r.get("ea_seconds")),
            _fmt(r.get("time_bea_over_bo")), _fmt(r.get("time_bea_over_ea"))]) + " |")
    write_atomic(cmp.output / "table.md", "\n".join(lines) + "\n")


def _fitness_cell(row: dict[str, Any], algo: str) -> str:
    if f"{algo}_best" not in row:
        return "n/a"
    return f"{row[f'{algo}_best']:.3f} ({row[f'{algo}_best_std']:.3f})"


COLOURS = {"bo": "tab:blue", "ea": "black", "bea": "tab:green"}


def _figure(cmp: Comparison, robot: str, per_algo: dict[str, Any]) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(6, 4))
    for algo, st in per_algo.items():
        c = st["curve"]
        n = min(len(r) for r in c)
        c = np.array([r[:n] for r in c])
        mean, sd = c.mean(axis=0), c.std(axis=0)
        x = np.arange(1, n + 1)
        ax.plot(x, mean, color=COLOURS[algo], label=algo.upper())
        ax.fill_between(x, mean - 2 * sd, mean + 2 * sd, color=COLOURS[algo], alpha=0.15,
                        linewidth=0)
        for s in sorted(set(st["switch_at"])):
            ax.axvline(s, color="purple", linestyle="--", linewidth=1)
    ax.set_xlabel("evaluations")
    ax.set_ylabel("best fitness so far")
    ax.set_title(f"{robot}: mean and 2 sd over {len(cmp.seeds)} seeds")
    ax.legend(loc="lower right")
    fig.tight_layout()
    with atomic_path(cmp.output / f"{robot}.png") as tmp:
        fig.savefig(tmp, dpi=120)
    plt.close(fig)
