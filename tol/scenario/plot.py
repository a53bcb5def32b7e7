"""The paper's figure of a scenario: where the robots were and how they went.

Hexagonal bins count the positions of all repetitions, sampled every 0.5 s as in the
paper; solid lines are the mean trajectories over the repetitions (time-aligned, each
run held at its last position once it ended); the target is a circle (fixed) or its
path a red line (moving, double: the leader in red, the chaser in blue). The figure is a
matplotlib ``Figure`` of its own, so drawing it never switches a notebook's backend.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
from matplotlib.figure import Figure
from matplotlib.patches import Circle

from tol.core.writing import atomic_path
from tol.scenario.run import Repetition

SIDE_COLOURS = {"left": "tab:orange", "ahead": "tab:blue", "right": "tab:green"}


def _padded(tracks: list[np.ndarray]) -> np.ndarray:
    n = max(len(t) for t in tracks)
    return np.array([np.vstack([t, np.repeat(t[-1:], n - len(t), axis=0)]) for t in tracks])


def _every_half_second(rep: Repetition, track: np.ndarray) -> np.ndarray:
    step = max(1, round(0.5 / max(rep.times[1] - rep.times[0], 1e-9))) if len(rep.times) > 1 \
        else 1
    return track[::step]


def title(scenario: str, robots: list[str], sensing: str) -> str:
    """What the figure shows: who follows what, and how the robots sensed it."""
    return {"fixed": f"{robots[0]}: fixed target ({sensing})",
            "moving": f"{robots[0]} follows a wheeled robot ({sensing})",
            "double": f"{' -> '.join(robots)} follow a moving target ({sensing})"}[scenario]


def scenario_figure(scenario: str, title: str, groups: dict[str, list[Repetition]],
                    reach: float = 0.2) -> Figure:
    """``groups`` maps a label (a fixed target's side, or "") to its repetitions."""
    fig = Figure(figsize=(5.5, 5.5))
    ax = fig.subplots()
    points = [_every_half_second(r, t) for reps in groups.values() for r in reps
              for t in r.robots]
    allp = np.vstack(points)
    hb = ax.hexbin(allp[:, 0], allp[:, 1], gridsize=28, mincnt=1, cmap="Greys", alpha=0.8,
                   linewidths=0.2)
    fig.colorbar(hb, ax=ax, shrink=0.7, label="positions (every 0.5 s, all repetitions)")
    for label, reps in groups.items():
        n_robots = len(reps[0].robots)
        for i in range(n_robots):
            mean = _padded([r.robots[i] for r in reps]).mean(axis=0)
            if scenario == "fixed":
                colour = SIDE_COLOURS.get(label, "tab:blue")
            else:
                colour = "tab:red" if (n_robots == 2 and i == 0) else "tab:blue"
            name = label or ("robot A" if n_robots == 2 and i == 0 else
                             "robot B" if n_robots == 2 else "robot")
            ax.plot(mean[:, 0], mean[:, 1], color=colour, linewidth=2, label=name)
        if scenario == "fixed":
            tx, ty = reps[0].target[0]
            ax.add_patch(Circle((tx, ty), reach, color=SIDE_COLOURS.get(label, "tab:red"),
                                fill=False, linestyle="--"))
            ax.plot(tx, ty, "o", color=SIDE_COLOURS.get(label, "tab:red"), markersize=9)
        else:
            target = _padded([r.target for r in reps]).mean(axis=0)
            ax.plot(target[:, 0], target[:, 1], color="red", linestyle="--", linewidth=1.5,
                    label="target path")
            ax.plot(*target[0], "o", color="red")
    ax.plot(0, 0, "k^", markersize=8, label="start")
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_xlabel("x (m, East)")
    ax.set_ylabel("y (m, North)")
    ax.set_title(title)
    ax.legend(loc="best", fontsize=8)
    fig.tight_layout()
    return fig


def draw(path: str | Path, scenario: str, title: str,
         groups: dict[str, list[Repetition]], reach: float = 0.2) -> Path:
    """The figure of :func:`scenario_figure` as a picture file (written atomically)."""
    with atomic_path(path) as tmp:
        scenario_figure(scenario, title, groups, reach).savefig(tmp, dpi=120)
    return Path(path)
