"""The 3-D grid of a genome: where each module sits and how it is turned.

Revolve's rule: the core is at (0, 0, 0) and each child is one grid step from its
parent in the direction of the parent's slot, after the parent's accumulated rotation.
Coordinates are in the robot's frame of reference: x grows East, y North (the camera's
direction), z up. A module's frame is the integer rotation whose columns are its
forward (away from the parent), left and up axes.
"""

from __future__ import annotations

from dataclasses import dataclass

import networkx as nx
import numpy as np

from tol.genome.graph import children_by_slot, root_of
from tol.genome.modules import BACK_SLOT, DEFAULT_CAMERA_SLOT, FRONT_SLOT, LEFT_SLOT, RIGHT_SLOT

# Slot directions in a module's own (forward, left, up) frame.
SLOT_DIRECTION = {
    BACK_SLOT: np.array([-1, 0, 0]),
    FRONT_SLOT: np.array([1, 0, 0]),
    LEFT_SLOT: np.array([0, 1, 0]),
    RIGHT_SLOT: np.array([0, -1, 0]),
}

_YAW_TO_NORTH = {
    # Rotation about z that turns the core's slot-1 frame so the camera slot faces North.
    FRONT_SLOT: np.array([[0, -1, 0], [1, 0, 0], [0, 0, 1]]),
    BACK_SLOT: np.array([[0, 1, 0], [-1, 0, 0], [0, 0, 1]]),
    LEFT_SLOT: np.array([[1, 0, 0], [0, 1, 0], [0, 0, 1]]),
    RIGHT_SLOT: np.array([[-1, 0, 0], [0, -1, 0], [0, 0, 1]]),
}


@dataclass(frozen=True)
class Cell:
    """A module's place on the grid: integer position and integer rotation matrix."""

    pos: tuple[int, int, int]
    rot: np.ndarray  # 3x3 ints, columns = forward, left, up in the frame of reference


def roll(rot: np.ndarray, degrees: int) -> np.ndarray:
    """Turn a frame about its own forward axis by a multiple of 90 degrees."""
    quarter = (degrees // 90) % 4
    f, left, up = rot[:, 0], rot[:, 1], rot[:, 2]
    for _ in range(quarter):
        left, up = up, -left
    return np.column_stack([f, left, up])


def child_frame(parent_rot: np.ndarray, slot: int, orientation: int) -> np.ndarray:
    """Frame of a child attached at ``slot`` of a parent with frame ``parent_rot``."""
    f = parent_rot @ SLOT_DIRECTION[slot]
    up = parent_rot[:, 2]
    left = np.cross(up, f)
    return roll(np.column_stack([f, left, up]), orientation)


def core_frame(camera_slot: int = DEFAULT_CAMERA_SLOT) -> np.ndarray:
    """The core's frame, turned so that its camera looks North (+y)."""
    return _YAW_TO_NORTH[camera_slot].copy()


def lattice(g: nx.DiGraph) -> dict[str, Cell]:
    """Grid cell of every module, walking the tree from the core.

    Assumes a tree rooted at the core (see :func:`tol.genome.checks.validate`);
    it does not check for collisions, it only places.
    """
    root = root_of(g)
    rot0 = core_frame(g.nodes[root].get("camera_slot", DEFAULT_CAMERA_SLOT))
    cells = {root: Cell((0, 0, 0), rot0)}
    stack = [root]
    while stack:
        node = stack.pop()
        cell = cells[node]
        for slot, child in sorted(children_by_slot(g, node).items()):
            rot = child_frame(cell.rot, slot, g.nodes[child].get("orientation", 0))
            pos = tuple(int(v) for v in np.add(cell.pos, rot[:, 0]))
            cells[child] = Cell(pos, rot)
            stack.append(child)
    return cells
