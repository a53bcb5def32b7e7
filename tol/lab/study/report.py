"""A study's report: per arm and generation, means over seeds with their spread.

``table.csv`` has one row per (arm, generation): best and mean fitness (mean and sd,
median and quartiles over seeds), the learning delta and the body traits; ``table.md``
the last generation of each arm, rank tests between the arms' final best fitness
(Mann-Whitney U, Wilcoxon signed-rank by seed, A12) and, with ``study.worlds``, each
arm's champions replayed on every world; ``fitness.png``, ``delta.png`` and
``traits.png`` the curves: the mean (solid, a band of one sd) and the median (dashed,
the interquartile band).
"""

from __future__ import annotations

import csv
import io
from typing import Any

import numpy as np
from matplotlib.figure import Figure
from sqlalchemy import select

from tol.core.provenance import made_by
from tol.core.settings import to_dict
from tol.core.writing import atomic_path, write_atomic
from tol.db.models import Experiment, Individual
from tol.db.rows import stored_versions
from tol.db.session import Database, open_database
from tol.evolution.archive import elites
from tol.evolution.selection import Member
from tol.lab.analysis.queries import SIZES, TRAITS, best, body_traits, learning_delta, summary
from tol.lab.analysis.statistics import SD, markdown, pairwise, sample_sd
from tol.lab.analysis.terrain_swap import stored_replays
from tol.lab.study.config import Arm, StudyConfig
from tol.lab.study.run import RepKey
from tol.trial.result import FAILED_FITNESS

MEASURES = ("best", "mean", "delta", *TRAITS)


def study_rows(cfg: StudyConfig, arms: list[Arm], reps: dict[RepKey, int]
               ) -> list[dict[str, Any]]:
    """One row per (arm, generation) with every measure's mean and sd over seeds."""
    db = open_database(cfg.database, create=False)
    rows = []
    for arm in arms:
        per_seed = []
        for seed in cfg.study.seeds:
            if (arm.name, seed) not in reps:
                continue
            exp = reps[(arm.name, seed)]
            gens = {g["generation"]: g for g in summary(db, exp)["generations"]}
            delta, traits = learning_delta(db, exp), body_traits(db, exp)
            per_seed.append({g: {"best": gens[g]["best"], "mean": gens[g]["mean"],
                                 "delta": delta.get(g, np.nan), **traits.get(g, {})}
                             for g in gens})
        if not per_seed:
            continue
        for g in sorted(set.intersection(*(set(p) for p in per_seed))):
            row: dict[str, Any] = {"arm": arm.name, "generation": g, "seeds": len(per_seed)}
            for m in MEASURES:
                v = np.array([p[g].get(m, np.nan) for p in per_seed], dtype=float)
                known = np.isfinite(v).any()
                row[m] = float(np.nanmean(v)) if known else None
                row[f"{m}_sd"] = sample_sd(v) if known else None
                for name, q in (("q1", 25), ("median", 50), ("q3", 75)):
                    row[f"{m}_{name}"] = float(np.nanpercentile(v, q)) if known else None
            rows.append(row)
    return rows


def write_report(cfg: StudyConfig, arms: list[Arm], reps: dict[RepKey, int],
                 command: str = "tol study") -> dict[str, Any]:
    """Write the table (CSV, Markdown), the figures and made.md (``command`` without the
    file's name); returns the rows and the tests."""
    rows = study_rows(cfg, arms, reps)
    out = cfg.output
    buf = io.StringIO()
    if rows:
        w = csv.DictWriter(buf, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerows(rows)
    write_atomic(out / "table.csv", buf.getvalue())
    db = open_database(cfg.database, create=False)
    finals = final_best(db, cfg, arms, reps)
    tests = pairwise(finals, paired=len({len(v) for v in finals.values()}) == 1)
    champions = champions_across_worlds(db, cfg, arms, reps)
    diversity = quality_diversity(db, cfg, arms, reps)
    write_atomic(out / "table.md", _markdown(cfg, rows, tests, champions, arms)
                 + _diversity_markdown(diversity))
    stored = stored_versions(db, Experiment, list(reps.values()))
    write_atomic(out / "made.md", made_by(f"{command} {cfg.study.name}", stored=stored,
                                             what="experiments"))
    for name, measures, label in (("fitness", ("best", "mean"), "fitness"),
                                  ("delta", ("delta",), "learned - inherited fitness"),
                                  ("traits", TRAITS, "mean per body")):
        fig = _figure(rows, measures, label)
        with atomic_path(out / f"{name}.png") as tmp:
            fig.savefig(tmp, dpi=110)
    return {"rows": rows, "tests": tests, "champions": champions,
            "quality_diversity": diversity, "output": str(out)}


def quality_diversity(db: Database, cfg: StudyConfig, arms: list[Arm],
                      reps: dict[RepKey, int]) -> dict[str, Any] | None:
    """Where an arm is MAP-Elites: every arm's repetitions measured on that arm's grid over
    every body the repetition found (all its newborns that learned), so that the arms are
    compared alike: per arm and seed the coverage and QD-score, with rank tests between
    the arms on each. None in a study without such an arm."""
    grids = [a.experiment.selection.archive for a in arms
             if a.experiment.selection.mode == "map_elites"]
    if not grids:
        return None
    grid = grids[0]
    per: dict[str, dict[str, list[float]]] = {}
    for arm in arms:
        got = per.setdefault(arm.name, {"coverage": [], "qd_score": []})
        for seed in cfg.study.seeds:
            if (arm.name, seed) not in reps:
                continue
            with db.session() as s:
                found = [Member.of(i) for i in s.scalars(select(Individual).where(
                    Individual.experiment_id == reps[(arm.name, seed)],
                    Individual.fitness.is_not(None)))]
            placed = elites(grid, [], found)
            got["coverage"].append(len(placed) / grid.cells)
            got["qd_score"].append(float(sum(m.fitness - FAILED_FITNESS for m, _ in placed)))
    return {"grid": to_dict(grid), "arms": per,
            "tests": {k: pairwise({a: v[k] for a, v in per.items()}) for k in
                      ("coverage", "qd_score")}}


def _diversity_markdown(found: dict[str, Any] | None) -> str:
    if found is None:
        return ""
    g = found["grid"]
    axes = ", ".join(f"{d} ({n} bins over {lo:g}-{hi:g})" for d, n, lo, hi in
                     zip(g["descriptors"], g["bins"], g["low"], g["high"], strict=True))
    lines = ["", "## Quality diversity", "",
             f"Every arm measured on the MAP-Elites grid over {axes}, from every body a "
             "repetition found (each cell's fittest): coverage is the share of cells filled, "
             f"the QD-score the sum over those elites of fitness - ({FAILED_FITNESS:g}); mean "
             f"({SD}) over seeds.", "", "| arm | coverage | QD-score |", "|---|---|---|"]
    for arm, v in found["arms"].items():
        lines.append(f"| {arm} | {np.mean(v['coverage']):.1%} ({sample_sd(v['coverage']):.1%})"
                     f" | {np.mean(v['qd_score']):.2f} ({sample_sd(v['qd_score']):.2f}) |")
    for key, what in (("qd_score", "the QD-score"), ("coverage", "the coverage")):
        if found["tests"][key]:
            lines += ["", *markdown(found["tests"][key], what)]
    return "\n".join(lines) + "\n"


def final_best(db: Database, cfg: StudyConfig, arms: list[Arm], reps: dict[RepKey, int]
               ) -> dict[str, list[float]]:
    """Per arm, the best fitness of the last generation of each seed's run (seed order)."""
    out: dict[str, list[float]] = {}
    for arm in arms:
        out[arm.name] = [summary(db, reps[(arm.name, seed)])["generations"][-1]["best"]
                         for seed in cfg.study.seeds if (arm.name, seed) in reps]
    return out


def champions_across_worlds(db: Database, cfg: StudyConfig, arms: list[Arm],
                            reps: dict[RepKey, int]) -> dict[str, dict[str, list[float]]]:
    """Per arm and world of ``study.worlds``: each seed's champion's fitness there."""
    out: dict[str, dict[str, list[float]]] = {}
    for arm in arms:
        per: dict[str, list[float]] = {w: [] for w in cfg.study.worlds}
        for seed in cfg.study.seeds:
            if (arm.name, seed) not in reps:
                continue
            exp = reps[(arm.name, seed)]
            scores = stored_replays(db, exp).get(best(db, 1, exp)[0]["key"], {})
            for w in per:
                if w in scores:
                    per[w].append(scores[w])
        out[arm.name] = per
    return out


def _markdown(cfg: StudyConfig, rows: list[dict[str, Any]], tests: list[dict[str, Any]],
              champions: dict[str, dict[str, list[float]]], arms: list[Arm]) -> str:
    lines = [f"# {cfg.study.name}", "",
             f"Seeds {', '.join(map(str, cfg.study.seeds))}; the last generation of each arm "
             f"(mean ({SD}) over seeds; delta: learned minus inherited fitness, of that "
             "generation's newborns; extent and height of the bodies in metres)."
             + _world_changes(arms), "",
             "| arm | generation | best | mean | delta | modules | hinges | limbs | extent "
             "| height |", "|---|---|---|---|---|---|---|---|---|---|"]
    last: dict[str, dict[str, Any]] = {}
    for r in rows:
        last[r["arm"]] = r
    for r in last.values():
        cells = [f"{r[m]:.3f} ({r[m + '_sd']:.3f})" if r[m] is not None else "n/a"
                 for m in ("best", "mean", "delta")]
        cells += [f"{r[m]:.1f}" for m in ("modules", "hinges", "limbs")]
        cells += [f"{r[m]:.3f}" for m in SIZES]
        lines.append(f"| {r['arm']} | {r['generation']} | " + " | ".join(cells) + " |")
    if tests:
        lines += ["", *markdown(tests, "the last generation's best fitness")]
    worlds = list(cfg.study.worlds)
    if worlds and any(any(v) for per in champions.values() for v in per.values()):
        lines += ["", f"Each seed's champion replayed on every world (mean ({SD}) over seeds):", "",
                  "| arm | " + " | ".join(worlds) + " |", "|---" * (1 + len(worlds)) + "|"]
        for arm, per in champions.items():
            lines.append(f"| {arm} | " + " | ".join(
                f"{np.mean(per[w]):.3f} ({sample_sd(per[w]):.3f})" if per[w] else "n/a"
                for w in worlds) + " |")
    return "\n".join(lines) + "\n"


def _figure(rows: list[dict[str, Any]], measures: tuple[str, ...], label: str) -> Figure:
    cols = min(3, len(measures))
    lines = -(-len(measures) // cols)
    fig = Figure(figsize=(4 * cols, 3.4 * lines))
    axes = np.atleast_1d(fig.subplots(lines, cols)).ravel()
    for ax in axes[len(measures):]:
        ax.set_visible(False)
    axes = axes[: len(measures)]
    arms = list(dict.fromkeys(r["arm"] for r in rows))
    for ax, m in zip(axes, measures, strict=True):
        for arm in arms:
            mine = [r for r in rows if r["arm"] == arm and r[m] is not None]
            if not mine:
                continue
            g = np.array([r["generation"] for r in mine])
            y = np.array([r[m] for r in mine])
            sd = np.array([r[m + "_sd"] for r in mine])
            (line,) = ax.plot(g, y, label=arm)
            ax.fill_between(g, y - sd, y + sd, alpha=0.12, linewidth=0, color=line.get_color())
            ax.plot(g, [r[m + "_median"] for r in mine], linestyle="--", linewidth=1,
                    color=line.get_color())
            ax.fill_between(g, [r[m + "_q1"] for r in mine], [r[m + "_q3"] for r in mine],
                            alpha=0.2, linewidth=0, color=line.get_color())
        ax.set_xlabel("generation")
        ax.set_ylabel(f"{m} ({label})" if len(measures) > 1 else label)
        ax.set_title(m)
    axes[0].legend(fontsize=8)
    fig.tight_layout()
    return fig


def _world_changes(arms: list[Arm]) -> str:
    """What the table's fitness means for arms whose world changes."""
    said = []
    for arm in arms:
        exp = arm.experiment
        if not exp.world.changes:
            continue
        how = ("its survivors re-scored in each new world before selection, so its best "
               "and mean are fitness on the ground it lives on" if
               exp.selection.world_change == "rescore" else
               "its survivors keeping the fitness of the world they learned in, so its best "
               "and mean mix worlds")
        said.append(f" The world of {arm.name} changes (at generation"
                    f"{'s' if len(exp.world.changes) > 1 else ''} "
                    f"{', '.join(str(c['generation']) for c in exp.world.changes)}), {how} "
                    f"(selection.world_change = '{exp.selection.world_change}').")
    return "".join(said)
