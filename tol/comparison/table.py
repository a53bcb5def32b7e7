"""A comparison's table as CSV (every number) and Markdown (the paper's view)."""

from __future__ import annotations

import csv
import io
from typing import Any

from tol.comparison.config import ComparisonConfig
from tol.comparison.stats import LATE


def csv_text(rows: list[dict[str, Any]]) -> str:
    keys = sorted({k for r in rows for k in r if k != "robot"})
    buf = io.StringIO()
    w = csv.DictWriter(buf, fieldnames=["robot", *keys])
    w.writeheader()
    w.writerows(rows)
    return buf.getvalue()


def markdown_text(cmp: ComparisonConfig, rows: list[dict[str, Any]],
                  machine: dict[str, Any]) -> str:
    lrn = cmp.learning
    lines = [f"# {cmp.compare.name}: BEA vs BO vs EA",
             "",
             f"Seed{'s' if len(cmp.compare.seeds) > 1 else ''} "
             f"{', '.join(map(str, cmp.compare.seeds))}; {lrn.budget} evaluations of "
             f"{lrn.trial.duration:g} s; BEA switches after {lrn.bea.switch_after} "
             f"({lrn.bea.switch}); {cmp.execution.processes} runs side by side on "
             f"{machine['cpu']} ({machine['cores']} cores), MuJoCo {machine['mujoco']}. "
             "Fitness: mean (sd) of each run's best; time: mean simulation + optimiser "
             "seconds per run." + _switches(rows, lrn.bea.switch),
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
    lines += ["", "Where the time goes (means per run; physics: simulation seconds per trial; "
              "late ask: optimiser milliseconds per evaluation over the last "
              f"{lrn.budget - int(LATE * lrn.budget)} evaluations):",
              "", "| robot | learner | simulation (s) | optimiser (s) | optimiser share "
              "| physics per trial (s) | late ask (ms) |", "|---|---|---|---|---|---|---|"]
    for r in rows:
        for algo in cmp.compare.algorithms:
            if f"{algo}_simulation_seconds" not in r:
                continue
            sim, opt = r[f"{algo}_simulation_seconds"], r[f"{algo}_optimizer_seconds"]
            lines.append(f"| {r['robot']} | {algo.upper()} | {sim:.1f} | {opt:.1f} | "
                         f"{opt / max(sim + opt, 1e-12):.1%} | "
                         f"{r[f'{algo}_seconds_per_trial']:.3f} | "
                         f"{1e3 * r[f'{algo}_late_optimizer_seconds']:.1f} |")
    return "\n".join(lines) + "\n"


def _switches(rows: list[dict[str, Any]], rule: str) -> str:
    """Where the BEA switched, per robot, when the rule decides it (not a fixed count)."""
    if rule == "evaluations":
        return ""
    cells = [f"{r['robot']} {r['bea_switch_at_mean']:.0f} ({r['bea_switch_at_min']}-"
             f"{r['bea_switch_at_max']})" for r in rows if "bea_switch_at_mean" in r]
    return " BEA switched after (mean, min-max evaluations): " + ", ".join(cells) + "." \
        if cells else ""


def _fmt(v: Any) -> str:
    if v is None:
        return "n/a"
    return f"{v:.3f}" if isinstance(v, float) else str(v)


def _fitness_cell(row: dict[str, Any], algo: str) -> str:
    if f"{algo}_best" not in row:
        return "n/a"
    return f"{row[f'{algo}_best']:.3f} ({row[f'{algo}_best_std']:.3f})"
