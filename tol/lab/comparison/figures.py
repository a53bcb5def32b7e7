"""A comparison's figure per robot: best fitness against evaluations, per learner."""

from __future__ import annotations

from typing import Any

import numpy as np
from matplotlib.figure import Figure

from tol.learn.registry import colour


def curves_figure(robot: str, per_learner: dict[str, Any], n_seeds: int) -> Figure:
    """The mean (solid, with a band of two standard deviations) and the median (dashed,
    with the interquartile band) over seeds; the switch points dotted."""
    fig = Figure(figsize=(6, 4))
    ax = fig.subplots()
    for learner, st in per_learner.items():
        c = st["curve"]
        n = min(len(r) for r in c)
        c = np.array([r[:n] for r in c])
        mean, sd = c.mean(axis=0), c.std(axis=0)
        x = np.arange(1, n + 1)
        q1, median, q3 = np.percentile(c, [25, 50, 75], axis=0)
        ax.plot(x, mean, color=colour(learner), label=f"{learner.upper()} mean")
        ax.fill_between(x, mean - 2 * sd, mean + 2 * sd, color=colour(learner), alpha=0.1,
                        linewidth=0)
        ax.plot(x, median, color=colour(learner), linestyle="--", linewidth=1,
                label=f"{learner.upper()} median")
        ax.fill_between(x, q1, q3, color=colour(learner), alpha=0.2, linewidth=0)
        for s in sorted(set(st["switch_at"])):
            ax.axvline(s, color=colour(learner), linestyle=":", linewidth=1)
    ax.set_xlabel("evaluations")
    ax.set_ylabel("best fitness so far")
    ax.set_title(f"{robot}: {n_seeds} seeds (mean and 2 sd; median and quartiles)")
    ax.legend(loc="lower right", fontsize=7, ncol=2)
    fig.tight_layout()
    return fig
