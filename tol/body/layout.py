"""Morphogenesis, first half: a genome becomes a body with every part placed in 3-D.

The body is free of simulation: boxes with pose, size and mass, grouped into rigid
links (the core with everything rigidly attached to it, and each hinge's moving side
with what hangs from it), and the hinge joints with their place in the robot's frame of
reference. Positions are metres in the frame of reference at rest (x East, y North,
z up), the core's centre at the origin.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cache
from pathlib import Path

import networkx as nx
import numpy as np

from tol.body.hardware import HARDWARE, Hardware
from tol.core.errors import InputError
from tol.core.settings import ConfigError
from tol.genome.checks import GenomeError, validate
from tol.genome.graph import children_by_slot, kind_of, module_stats, root_of
from tol.genome.io import find_genome, load_genome, read_revolve, save_genome
from tol.genome.lattice import SLOT_DIRECTION, Cell, lattice

# A joint's side of the spine by the sign of its grid x (the paper's rule), in report order.
JOINT_SIDES = {-1: "left", 1: "right", 0: "middle"}
OVERLAP_TOLERANCE = 1e-6  # m; boxes that only touch are fine


class BodyError(GenomeError):
    """A valid genome whose body cannot be built (for example parts that overlap)."""


@dataclass(frozen=True)
class Box:
    """One solid part: a module, or one half of a hinge."""

    module: str
    part: str  # one of its kind's parts (tol.genome.modules.ModuleKind.parts)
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
    position: np.ndarray  # m, a point on the axis
    axis: np.ndarray  # unit vector; positive rotation follows the right-hand rule
    parent_link: str

    @property
    def x(self) -> int:
        return self.grid[0]

    @property
    def y(self) -> int:
        return self.grid[1]

    @property
    def sign(self) -> int:
        """-1 left of the spine, +1 right, 0 on it; a target's angle has the same signs."""
        return (self.x > 0) - (self.x < 0)

    @property
    def side(self) -> str:
        """left (x < 0), right (x > 0) or middle (x == 0)."""
        return JOINT_SIDES[self.sign]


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
        return module_stats(self.genome)["bricks"]


def joint_order(grid: tuple[int, int, int]) -> tuple[int, int, int]:
    """Sort key of oscillators: North to South, then West to East, then bottom to top."""
    x, y, z = grid
    return (-y, x, z)


def build_body(g: nx.DiGraph, hardware: Hardware = HARDWARE) -> Body:
    """Validate a genome and place its parts; raises GenomeError or BodyError.

    Every kind is laid out alike: its parts in a row from the middle of its back face
    outwards, a joint in the part that holds it, its children at the middle of the faces
    of the box its parts make. The core, which hangs from nothing, is centred on the origin.
    """
    validate(g)
    cells = lattice(g)
    core = root_of(g)
    hw = hardware
    boxes: list[Box] = []
    joints: list[Joint] = []
    core_rot = cells[core].rot.astype(float)
    # (node, the middle of its back face, the rigid link it joins)
    core_length = sum(hw.part(p)[0][0] for p in kind_of(g, core).parts)
    stack = [(core, -core_rot[:, 0] * core_length / 2, core)]
    while stack:
        node, origin, link = stack.pop()
        kind = kind_of(g, node)
        rot = cells[node].rot.astype(float)
        f = rot[:, 0]
        parts = kind.parts[::-1] if g.nodes[node].get("reversed") else kind.parts
        along = 0.0  # from the back face to the start of the part
        for i, part in enumerate(parts):
            size, mass = hw.part(part)
            center = along + size[0] / 2
            moves = kind.joint is not None and i > 0  # parts past the first turn on the joint
            boxes.append(Box(node, part, node if moves else link, origin + f * center, rot,
                             np.array(size), mass))
            if part == kind.joint:
                # The axis lies joint_offset from the servo's centre towards the other part.
                toward = 1.0 if i == 0 else -1.0
                pivot = origin + f * (center + toward * hw.joint_offset)
                joints.append(Joint(node, cells[node].pos, pivot, rot[:, 1].copy(), link))
            along += size[0]
        width = max(hw.part(p)[0][1] for p in parts)
        child_link = node if kind.joint is not None else link
        for slot, child in children_by_slot(g, node).items():
            # The middle of the slot's face: (1 + dx) / 2 lengths on, dy / 2 widths across.
            face = np.array([along, width, 0.0]) * (SLOT_DIRECTION[slot] + (1, 0, 0)) / 2
            stack.append((child, origin + rot @ face, child_link))
    joints.sort(key=lambda j: joint_order(j.grid))
    body = Body(str(g.graph.get("name", "robot")), g, cells, tuple(boxes), tuple(joints), core,
                hw)
    _check_overlaps(body)
    return body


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


def import_revolve(src: str | Path, output: str | Path) -> nx.DiGraph:
    """A Revolve YAML body as a tol genome file: read (:func:`tol.genome.io.read_revolve`),
    refused if it cannot be built, then written atomically."""
    g = read_revolve(src)
    build_body(g)  # refuse bodies that cannot be built, before writing anything
    save_genome(g, output)
    return g


@cache
def check_genome(name: str, key: str) -> None:
    """A genome a file names (``key``) must load and build, before any work (each is read
    once per process)."""
    try:
        build_body(load_genome(find_genome(name)))
    except InputError as e:
        raise ConfigError(key, f"genome {name!r}: {e}") from None
