"""A study's report: per arm and generation, means over seeds with their spread.

``table.csv`` has one row per (arm, generation): best and mean fitness (mean and sd over
seeds), the learning delta and the body traits; ``table.md`` the last generation of each
arm; ``fitness.png``, ``delta.png`` and ``traits.png`` the curves with bands of one sd.
"""

from __future__ import annotations

import csv
import io
from typing import Any

import numpy as np
from matplotlib.figure import Figure

from tol.db.queries import TRAITS, body_traits, learning_delta, summary
from tol.db.session import open_database
from tol.files import atomic_path, write_atomic
from tol.study.config import Arm, StudyConfig
from tol.study.run import RepKey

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
                row[m] = float(np.nanmean(v)) if np.isfinite(v).any() else None
                row[f"{m}_sd"] = float(np.nanstd(v)) if np.isfinite(v).any() else None
            rows.append(row)
    return rows


def write_report(cfg: StudyConfig, arms: list[Arm], reps: dict[RepKey, int]
                 ) -> dict[str, Any]:
    rows = study_rows(cfg, arms, reps)
    out = cfg.output
    buf = io.StringIO()
    if rows:
        w = csv.DictWriter(buf, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerows(rows)
    write_atomic(out / "table.csv", buf.getvalue())
    write_atomic(out / "table.md", _markdown(cfg, rows))
    for name, measures, label in (("fitness", ("best", "mean"), "fitness"),
                                  ("delta", ("delta",), "learned - inherited fitness"),
                                  ("traits", TRAITS, "mean per body")):
        fig = _figure(rows, measures, label)
        with atomic_path(out / f"{name}.png") as tmp:
            fig.savefig(tmp, dpi=110)
    return {"rows": rows, "output": str(out)}


def _markdown(cfg: StudyConfig, rows: list[dict[str, Any]]) -> str:
    lines = [f"# {cfg.study.name}", "",
             f"Seeds {', '.join(map(str, cfg.study.seeds))}; the last generation of each arm "
             "(mean (sd) over seeds; delta: learned minus inherited fitness, of that "
             "generation's newborns).", "",
             "| arm | generation | best | mean | delta | modules | hinges | limbs |",
             "|---|---|---|---|---|---|---|---|"]
    last: dict[str, dict[str, Any]] = {}
    for r in rows:
        last[r["arm"]] = r
    for r in last.values():
        cells = [f"{r[m]:.3f} ({r[m + '_sd']:.3f})" if r[m] is not None else "n/a"
                 for m in ("best", "mean", "delta")]
        cells += [f"{r[m]:.1f}" for m in ("modules", "hinges", "limbs")]
        lines.append(f"| {r['arm']} | {r['generation']} | " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"


def _figure(rows: list[dict[str, Any]], measures: tuple[str, ...], label: str) -> Figure:
    fig = Figure(figsize=(4 * len(measures), 3.4))
    axes = np.atleast_1d(fig.subplots(1, len(measures)))
    arms = list(dict.fromkeys(r["arm"] for r in rows))
    for ax, m in zip(axes, measures, strict=True):
        for arm in arms:
            mine = [r for r in rows if r["arm"] == arm and r[m] is not None]
            if not mine:
                continue
            g = np.array([r["generation"] for r in mine])
            y = np.array([r[m] for r in mine])
            sd = np.array([r[m + "_sd"] for r in mine])
            ax.plot(g, y, label=arm)
            ax.fill_between(g, y - sd, y + sd, alpha=0.2, linewidth=0)
        ax.set_xlabel("generation")
        ax.set_ylabel(f"{m} ({label})" if len(measures) > 1 else label)
        ax.set_title(m)
    axes[0].legend(fontsize=8)
    fig.tight_layout()
    return fig
