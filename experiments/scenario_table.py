"""The README's scenario tables, from the JSON that the scenario scripts wrote.

    python experiments/scenario_table.py

Rows: each robot with the camera at every controller step (``scenarios.sh``), with a
5-Hz camera and open loop (``scenario_baselines.sh``); a missing file prints n/a.
"""

from __future__ import annotations

import json
from pathlib import Path

from tol.genome.names import SEED_ROBOTS

OUT = Path(__file__).resolve().parent / "results" / "scenarios"
MODES = {"camera, 20 Hz": ("", OUT), "camera, 5 Hz": ("_camera5", OUT / "baselines"),
         "open loop": ("_open", OUT / "baselines")}


def load(folder: Path, robot: str, scenario: str, suffix: str) -> dict | None:
    path = folder / f"{robot}_{scenario}{suffix}.json"
    return json.loads(path.read_text())["groups"] if path.exists() else None


def fixed_cell(groups: dict | None, side: str) -> str:
    if groups is None:
        return "n/a"
    s = groups[side]["summary"]
    reached = s["reached_fraction"]
    return f"{reached:.0%} in {s['time_to_reach_mean']:.1f} s" if reached else "0 %"


def follow_cell(groups: dict | None, key: str, prefix: str = "") -> str:
    if groups is None:
        return "n/a"
    s = groups[key]["summary"]
    return f"{s[prefix + 'mean_distance_mean']:.2f} / {s[prefix + 'max_distance']:.2f}"


def main() -> None:
    print("| robot | sensing | fixed left | fixed ahead | fixed right | moving "
          "| double: A | double: B following A |")
    print("|---|---|---|---|---|---|---|---|")
    for robot in SEED_ROBOTS:
        for mode, (suffix, folder) in MODES.items():
            fixed = load(folder, robot, "fixed", suffix)
            moving = load(folder, robot, "moving", suffix)
            double = load(folder, robot, "double", suffix)
            cells = [fixed_cell(fixed, side) for side in ("left", "ahead", "right")]
            cells += [follow_cell(moving, "moving"), follow_cell(double, "double"),
                      follow_cell(double, "double", "follower_")]
            print(f"| {robot} | {mode} | " + " | ".join(cells) + " |")


if __name__ == "__main__":
    main()
