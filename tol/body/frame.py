"""The robot's frame of reference and the CPG topology it implies.

The core is the origin, the camera's direction is North, every module has a grid
(x, y) with x growing East. Hinges are left (x < 0), right (x > 0) or middle (x = 0).
Two hinges are neighbours, and their oscillators coupled, when their grid cells are at
Manhattan distance 2 (Revolve's rule; in 3-D for bodies that leave the ground plane).
"""

from __future__ import annotations

from typing import Any

from tol.body.layout import JOINT_SIDES, Body


def couplings(body: Body) -> list[tuple[int, int]]:
    """Coupled oscillator pairs (i, j), i < j, as indices into ``body.joints``."""
    pairs = []
    joints = body.joints
    for i in range(len(joints)):
        for j in range(i + 1, len(joints)):
            a, b = joints[i].grid, joints[j].grid
            if sum(abs(p - q) for p, q in zip(a, b, strict=True)) == 2:
                pairs.append((i, j))
    return pairs


def frame_of_reference(body: Body) -> dict[str, Any]:
    """The body summary printed by ``tol body info``."""
    modules = [
        {"id": n, "type": body.genome.nodes[n]["type"], "x": c.pos[0], "y": c.pos[1],
         "z": c.pos[2]}
        for n, c in body.cells.items()
    ]
    joints = [{"id": j.module, "x": j.x, "y": j.y, "z": j.grid[2], "side": j.side,
               "axis": "vertical" if abs(j.axis[2]) > 0.5 else "horizontal"}
              for j in body.joints]
    pairs = couplings(body)
    return {
        "name": body.name,
        "modules": body.n_modules,
        "hinges": body.n_hinges,
        "bricks": body.n_bricks,
        "coupled_pairs": len(pairs),
        "cpg_weights": len(body.joints) + len(pairs),
        "sides": {s: sum(1 for j in body.joints if j.side == s) for s in JOINT_SIDES.values()},
        "joints": joints,
        "couplings": [[body.joints[i].module, body.joints[j].module] for i, j in pairs],
        "grid": modules,
    }
