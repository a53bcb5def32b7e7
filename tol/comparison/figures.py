"""A comparison's figure per robot: best fitness against evaluations, per learner."""

from __future__ import annotations

from typing import Any

import numpy as np
from matplotlib.figure import Figure

from tol.learn.registry import colour


def curves_figure(robot: str, per_algo: dict[str, Any], n_seeds: int) -> Figure:
    """Mean and a band of two standard deviations over seeds; the switch points dashed."""
    fig = Figure(figsize=(6, 4))
    ax = fig.subplots()
    for algo, st in per_algo.items():
        c = st["curve"]
        n = min(len(r) for r in c)
        c = np.array([r[:n] for r in c])
        mean, sd = c.mean(axis=0), c.std(axis=0)
        x = np.arange(1, n + 1)
        ax.plot(x, mean, color=colour(algo), label=algo.upper())
        ax.fill_between(x, mean - 2 * sd, mean + 2 * sd, color=colour(algo), alpha=0.15,
                        linewidth=0)
        for s in sorted(set(st["switch_at"])):
            ax.axvline(s, color="purple", linestyle="--", linewidth=1)
    ax.set_xlabel("evaluations")
    ax.set_ylabel("best fitness so far")
    ax.set_title(f"{robot}: mean and 2 sd over {n_seeds} seeds")
    ax.legend(loc="lower right")
    fig.tight_layout()
    return fig
