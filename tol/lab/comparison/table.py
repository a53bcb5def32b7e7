"""A comparison's table as CSV (every number) and Markdown (the paper's view)."""

from __future__ import annotations

import csv
import io
from typing import Any

from tol.lab.analysis.statistics import SD, markdown
from tol.lab.comparison.config import ComparisonConfig
from tol.lab.comparison.stats import LATE
from tol.learn.registry import describe


def csv_text(rows: list[dict[str, Any]]) -> str:
    keys = sorted({k for r in rows for k in r if k != "robot"})
    buf = io.StringIO()
    w = csv.DictWriter(buf, fieldnames=["robot", *keys])
    w.writeheader()
    w.writerows(rows)
    return buf.getvalue()


def markdown_text(cmp: ComparisonConfig, rows: list[dict[str, Any]],
                  machine: dict[str, Any],
                  tests: dict[str, list[dict[str, Any]]] | None = None) -> str:
    lrn, learners = cmp.learning, cmp.compare.learners
    focus, others = learners[0], learners[1:]
    names = {a: a.upper() for a in learners}
    head = ["robot", *(f"{names[a]} fitness" for a in learners),
            *(f"{names[focus]}/{names[o]} fitness" for o in others),
            *(f"{names[a]} time (s)" for a in learners),
            *(f"{names[focus]}/{names[o]} time" for o in others)]
    lines = [f"# {cmp.compare.name}: {' vs '.join(names.values())}",
             "",
             f"Seed{'s' if len(cmp.compare.seeds) > 1 else ''} "
             f"{', '.join(map(str, cmp.compare.seeds))}; {lrn.budget} evaluations of "
             f"{lrn.trial.duration:g} s; "
             + "".join(f"{said}; " for a in learners if (said := describe(a, lrn.tables()))) +
             f"written on {machine['cpu']} ({machine['cores']} cores), MuJoCo "
             f"{machine['mujoco']}; the file runs {cmp.execution.processes} side by side, and "
             "each run's time is what it measured where and beside what it ran; a time ratio "
             "is shown only where both learners' runs were made in one stretch on one "
             "machine, else n/a (not side by side). "
             f"Fitness: mean ({SD}) of each run's best, with n where fewer runs than seeds "
             "are stored; time: mean simulation + learner seconds per run."
             + _switches(rows, learners, lrn.bea.switch)
             + _changed_code(rows, learners),
             "", "| " + " | ".join(head) + " |", "|---" * len(head) + "|"]
    for r in rows:
        lines.append("| " + " | ".join([
            r["robot"], *(_fitness_cell(r, a, len(cmp.compare.seeds)) for a in learners),
            *(_fmt(r.get(f"fitness_{focus}_over_{o}")) for o in others),
            *(_fmt(r.get(f"{a}_seconds")) for a in learners),
            *(_fmt(r.get(f"time_{focus}_over_{o}")) for o in others)]) + " |")
    lines += ["", "Where the time goes (means per run; physics: simulation seconds per trial; "
              "late ask: learner milliseconds per evaluation over the last "
              f"{lrn.budget - int(LATE * lrn.budget)} evaluations; load: the machine's "
              "1-minute load per core when the runs started, n/a where not recorded):",
              "", "| robot | learner | simulation (s) | learner time (s) | learner share "
              "| physics per trial (s) | late ask (ms) | load at start |",
              "|---|---|---|---|---|---|---|---|"]
    for r in rows:
        for learner in learners:
            if f"{learner}_simulation_seconds" not in r:
                continue
            sim, opt = r[f"{learner}_simulation_seconds"], r[f"{learner}_learner_seconds"]
            lines.append(f"| {r['robot']} | {names[learner]} | {sim:.1f} | {opt:.1f} | "
                         f"{opt / max(sim + opt, 1e-12):.1%} | "
                         f"{r[f'{learner}_seconds_per_trial']:.3f} | "
                         f"{1e3 * r[f'{learner}_late_learner_seconds']:.1f} | "
                         f"{_load(r.get(f'{learner}_load_at_start'))} |")
    for robot, pairs in (tests or {}).items():
        if pairs:
            lines += ["", f"### {robot}", "", *markdown(pairs, "the runs' best fitness")]
    return "\n".join(lines) + "\n"


def _switches(rows: list[dict[str, Any]], learners: tuple[str, ...], rule: str) -> str:
    """Where a learner switched, per robot, when a rule decides it (not a fixed count)."""
    if rule == "evaluations":
        return ""
    cells = [f"{a.upper()} on {r['robot']} {r[f'{a}_switch_at_mean']:.0f} "
             f"({r[f'{a}_switch_at_min']}-{r[f'{a}_switch_at_max']})"
             for r in rows for a in learners if f"{a}_switch_at_mean" in r]
    return " Switched after (mean, min-max evaluations): " + ", ".join(cells) + "." \
        if cells else ""


def _load(v: float | None) -> str:
    return "n/a" if v is None else f"{v:.2f}"


def _fmt(v: Any) -> str:
    if v is None:
        return "n/a"
    return f"{v:.3f}" if isinstance(v, float) else str(v)


def _fitness_cell(row: dict[str, Any], learner: str, seeds: int) -> str:
    if f"{learner}_best" not in row:
        return "n/a"
    runs = row[f"{learner}_runs"]
    return f"{row[f'{learner}_best']:.3f} ({row[f'{learner}_best_std']:.3f})" + \
        (f", n {runs}" if runs < seeds else "")


def _changed_code(rows: list[dict[str, Any]], learners: tuple[str, ...]) -> str:
    """A sentence on runs that went on after their code changed, if any did."""
    n = sum(r.get(f"{a}_changed_code") or 0 for r in rows for a in learners)
    return (f" {n} of the runs went on after code of the user's changed "
            "(--accept-changed-code): they mix two versions of it, both recorded in their "
            "sources." if n else "")
