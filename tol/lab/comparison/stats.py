"""The numbers of a comparison: per robot and learner, the best fitness, the time, the curves."""

from __future__ import annotations

from datetime import datetime
from typing import Any

import numpy as np
from sqlalchemy import select

from tol.db.models import LearningRun, TrialRecord
from tol.db.session import Database
from tol.lab.analysis.statistics import sample_sd
from tol.lab.comparison.run import RunKey
from tol.trial.result import seen_fitness


def curves(db: Database, run_ids: list[int], budget: int) -> np.ndarray:
    """Best fitness so far after each evaluation, one row per run."""
    rows = []
    with db.session() as s:
        for rid in run_ids:
            f = s.scalars(select(TrialRecord.fitness).where(TrialRecord.run_id == rid)
                          .order_by(TrialRecord.index)).all()
            seen = np.array([seen_fitness(v) for v in f[:budget]], dtype=float)
            rows.append(np.maximum.accumulate(seen))  # as the learner saw it
    return np.array(rows)


LATE = 0.9  # "late" evaluations: the last tenth of the budget, where BO's asks cost most


def late_learner_seconds(db: Database, run_ids: list[int], budget: int) -> float:
    """Mean learner seconds per evaluation over the last tenth of the budget: the cost of
    an ask at the paper's budget, under the load the runs really had."""
    with db.session() as s:
        rows = s.scalars(select(TrialRecord.wall_learner_seconds).where(
            TrialRecord.run_id.in_(run_ids), TrialRecord.index >= int(LATE * budget))).all()
    return float(np.mean(rows)) if rows else 0.0


def statistics(db: Database, runs: dict[RunKey, int], robots: list[str],
               learners: tuple[str, ...], seeds: tuple[int, ...], budget: int
               ) -> dict[str, dict[str, Any]]:
    """robot -> learner -> mean and sample sd of the best fitness, mean seconds, curves."""
    with db.session() as s:
        meta = {r.id: r for r in s.scalars(select(LearningRun).where(
            LearningRun.id.in_(list(runs.values()))))}
    stats: dict[str, dict[str, Any]] = {}
    for robot in [r for r in robots if any(k[0] == r for k in runs)]:
        stats[robot] = {}
        for learner in learners:
            ids = [runs[(robot, learner, s)] for s in seeds if (robot, learner, s) in runs]
            if not ids:
                continue
            best = [meta[i].best_fitness for i in ids]
            sim = [meta[i].simulation_seconds for i in ids]
            opt = [meta[i].learner_seconds for i in ids]
            trials = sum(meta[i].evaluations for i in ids)
            stats[robot][learner] = {
                "runs": len(ids), "best": [float(b) for b in best],
                "best_mean": float(np.mean(best)),
                "best_std": sample_sd(best),
                "seconds_mean": float(np.mean(sim) + np.mean(opt)),
                "simulation_seconds_mean": float(np.mean(sim)),
                "learner_seconds_mean": float(np.mean(opt)),
                "seconds_per_trial": float(sum(sim) / max(trials, 1)),
                "late_learner_seconds": late_learner_seconds(db, ids, budget),
                # where a learner recorded a switch of its own (the BEA's, from BO to the ES)
                "switch_at": [r["switch_at"] for i in ids
                              if "switch_at" in (r := meta[i].record or {})],
                "curve": curves(db, ids, budget),
                "spans": [_span(meta[i]) for i in ids],
                "hosts": {st["host"] for i in ids for st in meta[i].starts or ()},
                "load_at_start": _mean_or_none([st["load"] / st["cores"] for i in ids
                                                for st in (meta[i].starts or ())[:1]]),
                # runs continued or reused after their code changed (--accept-changed-code)
                "changed_code": sum("replaced" in (meta[i].sources or {}) for i in ids)}
    return stats


def _ratio(a: float, b: float) -> float | None:
    return a / b if b != 0 else None


def _mean_or_none(values: list[float]) -> float | None:
    return float(np.mean(values)) if values else None


def _span(run: LearningRun) -> tuple[datetime, datetime]:
    """When a run was made: from its creation (a comparison creates all it will run
    before the first starts, so the runs of one invocation chain, however the workers
    took them) to its end."""
    return run.created_at, max(run.finished_at or run.created_at, run.created_at)


def side_by_side(a: dict[str, Any], b: dict[str, Any]) -> bool:
    """Whether two learners' runs were made in one stretch on one machine: no host other
    than one (as their recorded starts say), and no gap in time between the runs (their
    spans chain into one), so that their times were measured under like conditions and
    their ratio means something."""
    if len(a["hosts"] | b["hosts"]) > 1:
        return False
    end = None
    for start, stop in sorted(a["spans"] + b["spans"]):
        if end is not None and start > end:
            return False
        end = stop if end is None else max(end, stop)
    return True


def robot_tests(stats: dict[str, dict[str, Any]]) -> dict[str, list[dict[str, Any]]]:
    """Per robot, rank tests and effect sizes between every pair of learners' best
    fitness (runs paired by seed for the Wilcoxon test)."""
    from tol.lab.analysis.statistics import pairwise

    return {robot: pairwise({a: st["best"] for a, st in per.items()},
                            paired=len({st["runs"] for st in per.values()}) == 1)
            for robot, per in stats.items()}


def table_rows(stats: dict[str, dict[str, Any]], focus: str) -> list[dict[str, Any]]:
    """One row per robot: each learner's numbers and the ratios of ``focus`` (the
    comparison's first learner, the BEA in the paper's) to the others."""
    rows = []
    for robot, per in stats.items():
        row: dict[str, Any] = {"robot": robot}
        for learner, st in per.items():
            row[f"{learner}_best"] = st["best_mean"]
            row[f"{learner}_best_std"] = st["best_std"]
            row[f"{learner}_seconds"] = st["seconds_mean"]
            row[f"{learner}_simulation_seconds"] = st["simulation_seconds_mean"]
            row[f"{learner}_learner_seconds"] = st["learner_seconds_mean"]
            row[f"{learner}_seconds_per_trial"] = st["seconds_per_trial"]
            row[f"{learner}_runs"] = st["runs"]
            row[f"{learner}_changed_code"] = st["changed_code"]
            row[f"{learner}_late_learner_seconds"] = st["late_learner_seconds"]
            row[f"{learner}_load_at_start"] = st["load_at_start"]
            if switches := st["switch_at"]:
                row[f"{learner}_switch_at_mean"] = float(np.mean(switches))
                row[f"{learner}_switch_at_min"] = min(switches)
                row[f"{learner}_switch_at_max"] = max(switches)
        if focus in per:
            for other in per:
                if other != focus:
                    row[f"fitness_{focus}_over_{other}"] = _ratio(per[focus]["best_mean"],
                                                                  per[other]["best_mean"])
                    # a time ratio only where both were measured under like conditions
                    row[f"time_{focus}_over_{other}"] = _ratio(
                        per[focus]["seconds_mean"], per[other]["seconds_mean"]) \
                        if side_by_side(per[focus], per[other]) else None
        rows.append(row)
    return rows
