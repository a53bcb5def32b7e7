"""The same learners under other settings: a comparison's runs set against the stored runs
of other comparison files (``compare.against``), such as the BEA with another switch.

Each file is read as a comparison of its own and its finished runs are found in its own
database, by its own settings; only the learners both compare, on the robots and seeds
both ran, are set side by side, paired by seed.
"""

from __future__ import annotations

from typing import Any

from tol.db.session import open_database
from tol.lab.analysis.statistics import SD, markdown, pairwise
from tol.lab.comparison.config import ComparisonConfig, load_comparison
from tol.lab.comparison.run import RunKey, completed_runs
from tol.lab.comparison.stats import statistics
from tol.learn.registry import describe


def against(cmp: ComparisonConfig, runs: dict[RunKey, int]) -> dict[str, Any]:
    """Per robot and learner: each setting's (this file's first) best fitness and switch
    points, and the pairwise tests between the settings."""
    c = cmp.compare
    settings = {c.name: (cmp, open_database(c.db, create=False), runs)}
    for name in c.against:
        other = load_comparison(name)
        db = open_database(other.compare.db, create=False)
        settings[other.compare.name] = (other, db, completed_runs(db, other))
    out: dict[str, Any] = {}
    for learner in c.learners:
        for robot in cmp.robot_names:
            per: dict[str, Any] = {}
            for label, (each, db, found) in settings.items():
                if learner not in each.compare.learners:
                    continue
                keys = {s: found[(robot, learner, s)] for s in c.seeds
                        if (robot, learner, s) in found}
                stats = statistics(db, {(robot, learner, s): i for s, i in keys.items()}, [robot],
                                   (learner,), tuple(keys), each.learning.budget)
                if robot in stats:
                    rule = describe(learner, each.learning.tables())
                    per[label] = stats[robot][learner] | {"seeds": list(keys), "rule": rule}
            if len(per) > 1:
                seeds = set.intersection(*(set(st["seeds"]) for st in per.values()))
                paired = {label: [b for s, b in zip(st["seeds"], st["best"], strict=True)
                                  if s in seeds] for label, st in per.items()}
                out.setdefault(learner, {})[robot] = {
                    "settings": {label: {k: st[k] for k in ("best", "best_mean", "best_std",
                                                            "switch_at", "seeds", "rule",
                                                            "seconds_mean")}
                                 for label, st in per.items()},
                    "tests": pairwise(paired, paired=True)}
    return out


def against_markdown(found: dict[str, Any]) -> list[str]:
    """The settings side by side per learner and robot, with their tests, as Markdown."""
    lines: list[str] = []
    for learner, robots in found.items():
        lines += ["", f"## {learner.upper()} under other settings", "",
                  f"The same learner's runs in other comparison files (fitness: mean ({SD}) of "
                  "each run's best; switched: mean and range of the evaluation where BO "
                  "handed over; time: simulation + learner seconds per run):", "",
                  "| robot | comparison | settings | seeds | fitness | switched | time (s) |",
                  "|---|---|---|---|---|---|---|"]
        for robot, per in robots.items():
            for label, st in per["settings"].items():
                sw = st["switch_at"]
                switched = f"{sum(sw) / len(sw):.0f} ({min(sw)}-{max(sw)})" if sw else "n/a"
                lines.append(f"| {robot} | {label} | {st['rule'] or 'n/a'} | "
                             f"{', '.join(map(str, st['seeds']))} | {st['best_mean']:.3f} "
                             f"({st['best_std']:.3f}) | {switched} | {st['seconds_mean']:.1f} |")
        for robot, per in robots.items():
            lines += ["", f"### {robot}: {learner.upper()} under each setting", "",
                      *markdown(per["tests"], "the runs' best fitness, paired by seed")]
    return lines
