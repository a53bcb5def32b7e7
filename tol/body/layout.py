"""Morphogenesis, first half: a genome becomes a body with every part placed in 3-D.

The body is free of simulation: boxes with pose, size and mass, grouped into rigid
links (the core with everything rigidly attached to it, and each hinge's moving side
with what hangs from it), and the hinge joints with their place in the robot's frame of
reference. Positions are metres in the frame of reference at rest (x East, y North,
z up), the core's centre at the origin.
"""

from __future__ import annotations

from dataclasses import dataclass

import networkx as nx
import numpy as np

from tol.body.hardware import HARDWARE, Hardware
from tol.genome.graph import children_by_slot, root_of
from tol.genome.lattice import SLOT_DIRECTION, Cell, lattice
from tol.genome.modules import BRICK, FRONT
from tol.genome.validate import GenomeError, validate

LEFT, RIGHT, MIDDLE = "left", "right", "middle"
OVERLAP_TOLERANCE = 1e-6  # m; boxes that only touch are fine


class BodyError(GenomeError):
    """A valid genome whose body cannot be built (for example parts that overlap)."""


@dataclass(frozen=True)
class Box:
    """One solid part: a module, or one half of a hinge."""

    module: str
    part: str  # "core", "brick", "frame" (hinge, fixed side) or "servo" (hinge, moving side)
    link: str  # id of the rigid link it belongs to: the core's id or a hinge's id
    center: np.ndarray
    rot: np.ndarray  # columns: forward, left, up
    size: np.ndarray  # full extents along forward, left, up
    mass: float

    def extents(self) -> np.ndarray:
        """Half extents along the frame-of-reference axes (boxes at rest are axis aligned)."""
        return np.abs(self.rot) @ (self.size / 2)


@dataclass(frozen=True)
class Joint:
    """A hinge joint in the robot's frame of reference."""

    module: str
    grid: tuple[int, int, int]
    side: str  # left (x < 0), right (x > 0) or middle (x == 0)
    position: np.ndarray  # m, a point on the axis
    axis: np.ndarray  # unit vector; positive rotation follows the right-hand rule
    parent_link: str

    @property
    def x(self) -> int:
        return self.grid[0]

    @property
    def y(self) -> int:
        return self.grid[1]


@dataclass(frozen=True)
class Body:
    """A robot's phenotype: placed boxes, rigid links and joints, no simulator inside."""

    name: str
    genome: nx.DiGraph
    cells: dict[str, Cell]
    boxes: tuple[Box, ...]
    joints: tuple[Joint, ...]  # in the canonical oscillator order, see :func:`joint_order`
    core: str
    hardware: Hardware

    @property
    def n_modules(self) -> int:
        return self.genome.number_of_nodes()

    @property
    def n_hinges(self) -> int:
        return len(self.joints)

    @property
    def n_bricks(self) -> int:
        return sum(1 for _, d in self.genome.nodes(data=True) if d["type"] == BRICK)



def side_of(x: int) -> str:
    """The paper's rule: left if x < 0, right if x > 0, middle on the spine."""
    return LEFT if x < 0 else RIGHT if x > 0 else MIDDLE


def joint_order(grid: tuple[int, int, int]) -> tuple[int, int, int]:
    """Sort key of oscillators: North to South, then West to East, then bottom to top."""
    x, y, z = grid
    return (-y, x, z)


def build_body(g: nx.DiGraph, hardware: Hardware = HARDWARE) -> Body:
    """Validate a genome and place its parts; raises GenomeError or BodyError."""
    validate(g)
    cells = lattice(g)
    core = root_of(g)
    hw = hardware
    boxes: list[Box] = []
    joints: list[Joint] = []
    # (node, attachment point, link it joins)
    core_rot = cells[core].rot
    boxes.append(Box(core, "core", core, np.zeros(3), core_rot, np.array(hw.core_size),
                     hw.core_mass))
    stack: list[tuple[str, np.ndarray, str]] = []
    for slot, child in children_by_slot(g, core).items():
        stack.append((child, _core_slot_point(core_rot, slot, hw), core))
    while stack:
        node, origin, link = stack.pop()
        kind = g.nodes[node]["type"]
        rot = cells[node].rot.astype(float)
        f, left = rot[:, 0], rot[:, 1]
        if kind == BRICK:
            length = hw.brick_size[0]
            boxes.append(Box(node, "brick", link, origin + f * length / 2, rot,
                             np.array(hw.brick_size), hw.brick_mass))
            ends = {
                1: origin + f * length,
                2: origin + f * length / 2 + left * hw.brick_size[1] / 2,
                3: origin + f * length / 2 - left * hw.brick_size[1] / 2,
            }
            child_link = link
        else:  # hinge: the first half is fixed to the parent, the second moves
            first, second = ("servo", "frame") if g.nodes[node].get("reversed") else (
                "frame", "servo")
            sizes = {"frame": np.array(hw.frame_size), "servo": np.array(hw.servo_size)}
            masses = {"frame": hw.frame_mass, "servo": hw.servo_mass}
            l1, l2 = sizes[first][0], sizes[second][0]
            boxes.append(Box(node, first, link, origin + f * l1 / 2, rot, sizes[first],
                             masses[first]))
            boxes.append(Box(node, second, node, origin + f * (l1 + l2 / 2), rot,
                             sizes[second], masses[second]))
            servo_center = l1 + l2 / 2 if second == "servo" else l1 / 2
            toward_frame = -1.0 if second == "servo" else 1.0
            pivot = origin + f * (servo_center + toward_frame * hw.joint_offset)
            grid = cells[node].pos
            joints.append(Joint(node, grid, side_of(grid[0]), pivot, left.copy(), link))
            ends = {1: origin + f * (l1 + l2)}
            child_link = node
        for slot, child in children_by_slot(g, node).items():
            stack.append((child, ends[slot], child_link))
    joints.sort(key=lambda j: joint_order(j.grid))
    body = Body(str(g.graph.get("name", "robot")), g, cells, tuple(boxes), tuple(joints), core,
                hw)
    _check_overlaps(body)
    return body


def _core_slot_point(core_rot: np.ndarray, slot: int, hw: Hardware) -> np.ndarray:
    direction = core_rot @ SLOT_DIRECTION[slot]
    half = hw.core_size[0] / 2 if slot in (0, FRONT) else hw.core_size[1] / 2
    return direction.astype(float) * half


def _check_overlaps(body: Body) -> None:
    """Refuse bodies whose parts interpenetrate at rest (the grid cannot see this:
    the core is twice a brick's size, and hinges are longer than bricks)."""
    g = body.genome
    boxes = body.boxes
    centers = np.array([b.center for b in boxes])
    halves = np.array([b.extents() for b in boxes])
    gap = np.abs(centers[:, None, :] - centers[None, :, :]) - (halves[:, None, :] + halves[None])
    overlap = np.all(gap < -OVERLAP_TOLERANCE, axis=2)
    for i, j in zip(*np.nonzero(np.triu(overlap, k=1)), strict=True):
        a, b = boxes[i].module, boxes[j].module
        if a == b or g.has_edge(a, b) or g.has_edge(b, a):
            continue
        raise BodyError(f"modules {a!r} and {b!r} overlap in space "
                        f"(their parts interpenetrate at rest)")
