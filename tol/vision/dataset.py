"""Labelled camera images rendered from the project's own worlds, for training and testing.

One world holds everything a scene may need: an observer robot whose core camera takes
the picture (babyA, whose front hinge would fill the view, so its own geoms are hidden
as the sensor hides them), the red target, the three seed robots, and a pool of
distractors: red objects of other shapes (balls, a flat box, a cube, a pole, a disc, a
bar), orange, pink and brown objects (a cylinder of the target's shape among them, so
colour must matter), and blue objects that are not robots. A scene re-poses and re-lights
that one compiled world (compiling and making a renderer are what is slow):

- the observer stands anywhere, facing anywhere, tilted by up to ~4 degrees as a
  walking robot is;
- the light varies: headlight ambient and diffuse levels, sun strength and direction,
  shadows on or off (the sensor renders without them by default, for speed);
- a positive (for kind "target" the cylinder, 0.2 to 4 m away; for kind "robot" one
  of spider9, gecko7, babyA with any heading and random joint angles, 0.5 to 4 m away;
  nearer than that a robot 0.45 m across no longer fits the view) at a bearing that
  keeps it wholly inside the field of view, in 70 % of the scenes;
- up to four distractors at bearings that do not overlap the positive.

Ground truth is geometric. For the target: the bearing, in the camera's frame, of the
cylinder's centre. For a robot (not a symmetric object): the middle of its angular
extent, from the corners of all its boxes, which is where a perfect box would put it.
The ground-truth box (which labels the ROIs for training and matches detections in the
evaluation) comes from a segmentation render.

Every scene is drawn from ``numpy.random.default_rng([seed, kind, split])``: the same
seed gives the same images; the training and held-out splits never share a stream.
"""

from __future__ import annotations

import colorsys
import math
from collections.abc import Iterator
from dataclasses import dataclass

import mujoco
import numpy as np

from tol.body import build_body
from tol.body.layout import Body
from tol.brain.steering import BETA_DEG
from tol.genome.io import load_genome
from tol.genome.names import SEED_ROBOTS
from tol.sim.model import RobotHandle, SimModel, add_robot, compile_world
from tol.sim.world import TARGET_HEIGHT, TARGET_RADIUS, add_target, new_world
from tol.vision.camera import DEFAULT_HEIGHT, DEFAULT_WIDTH, RobotCamera, subtree_geoms
from tol.vision.detect import Box

GENOMES = SEED_ROBOTS
OBSERVER = "babyA"
SPLITS = {"train": 0, "heldout": 1, "probe": 2}  # probe: only timed, for estimates
KIND_STREAM = {"target": 11, "robot": 12}
PARK_Z = -5.0  # unused objects wait under the floor
POSITIVE_SHARE = 0.7
TARGET_DISTANCE = (0.2, 4.0)  # m, from the camera to the cylinder's axis
ROBOT_DISTANCE = (0.5, 4.0)  # m, from the camera to the robot's core
EDGE_MARGIN = 1.0  # degrees between a positive and the edge of the view
SEPARATION = 3.0  # degrees between a positive's angular extent and a distractor's
MAX_TILT = 4.0  # degrees of roll and pitch of the observer
JOINT_SPREAD = 0.5  # rad, random hinge angles of a robot in view


@dataclass(frozen=True)
class DistractorSpec:
    """A distractor: MuJoCo shape and half sizes, and the colour family it is drawn from."""

    shape: str  # "box" (hx, hy, hz), "sphere" (r,), "cylinder" (r, half height)
    size: tuple[float, ...]
    colour: str  # a key of COLOURS


# Colour families as HSV ranges (hue in degrees); a scene draws one colour from each.
COLOURS: dict[str, tuple[tuple[float, float], tuple[float, float], tuple[float, float]]] = {
    "red": ((-5, 5), (0.8, 0.97), (0.6, 0.92)),
    "orange": ((22, 40), (0.8, 1.0), (0.8, 1.0)),
    "pink": ((318, 340), (0.35, 0.65), (0.85, 1.0)),
    "brown": ((20, 34), (0.55, 0.8), (0.3, 0.5)),
    "blue": ((210, 226), (0.85, 0.96), (0.55, 0.8)),
}
CONFUSABLE = {"target": ("red",), "robot": ("blue",)}

DISTRACTORS: tuple[DistractorSpec, ...] = (
    DistractorSpec("sphere", (0.05,), "red"),
    DistractorSpec("sphere", (0.1,), "red"),
    DistractorSpec("box", (0.15, 0.15, 0.02), "red"),  # flat
    DistractorSpec("box", (0.1, 0.1, 0.1), "red"),  # cube
    DistractorSpec("cylinder", (0.015, 0.3), "red"),  # pole
    DistractorSpec("cylinder", (0.15, 0.03), "red"),  # disc
    DistractorSpec("box", (0.25, 0.04, 0.04), "red"),  # bar
    DistractorSpec("cylinder", (TARGET_RADIUS, TARGET_HEIGHT / 2), "orange"),
    DistractorSpec("box", (0.1, 0.1, 0.1), "orange"),
    DistractorSpec("sphere", (0.1,), "pink"),
    DistractorSpec("cylinder", (TARGET_RADIUS, TARGET_HEIGHT / 2), "pink"),
    DistractorSpec("box", (0.15, 0.1, 0.1), "brown"),
    DistractorSpec("cylinder", (TARGET_RADIUS, TARGET_HEIGHT / 2), "brown"),
    DistractorSpec("box", (0.1, 0.1, 0.1), "blue"),  # cube
    DistractorSpec("box", (0.05, 0.05, 0.15), "blue"),  # column
    DistractorSpec("sphere", (0.08,), "blue"),
    DistractorSpec("box", (0.15, 0.15, 0.06), "blue"),  # slab
    DistractorSpec("cylinder", (0.06, 0.1), "blue"),
)

_SHAPES = {"box": mujoco.mjtGeom.mjGEOM_BOX, "sphere": mujoco.mjtGeom.mjGEOM_SPHERE,
           "cylinder": mujoco.mjtGeom.mjGEOM_CYLINDER}


def add_distractor(spec: mujoco.MjSpec, name: str, shape: str, size: tuple[float, ...],
                   rgba: tuple[float, float, float, float],
                   xy: tuple[float, float] = (0.0, 0.0)) -> str:
    """A non-colliding mocap object resting on the floor, for the detector to ignore.

    ``size`` is MuJoCo's: half extents for a box, the radius for a sphere, the radius
    and half height for a cylinder.
    """
    if shape not in _SHAPES:
        raise ValueError(f"unknown distractor shape {shape!r}")
    half_height = {"box": size[-1], "sphere": size[0], "cylinder": size[-1]}[shape]
    padded = [*size, 0.0, 0.0][:3]
    body = spec.worldbody.add_body(name=name, pos=[xy[0], xy[1], 0.0], mocap=True)
    body.add_geom(name=f"{name}/geom", type=_SHAPES[shape], size=padded,
                  pos=[0, 0, half_height], rgba=list(rgba), contype=0, conaffinity=0)
    return name


@dataclass
class Scene:
    """One labelled image. ``box``/``alpha``/``distance`` are None without a positive."""

    kind: str
    image: np.ndarray  # RGB, (height, width, 3)
    box: Box | None
    alpha: float | None  # degrees, ground truth
    distance: float | None  # m, camera to the positive
    shadows: bool


@dataclass
class VisionWorld:
    """The compiled world, its renderer and where each object lives in it."""

    sim: SimModel
    data: mujoco.MjData
    camera: RobotCamera
    observer: RobotHandle
    hide: np.ndarray  # the observer's own geoms
    target: int  # mocap body id
    target_geoms: np.ndarray
    robots: list[RobotHandle]
    robot_geoms: list[np.ndarray]
    robot_hinges: list[np.ndarray]  # qpos addresses of each robot's hinges
    distractors: list[tuple[int, int, DistractorSpec]]  # (mocap body, geom, spec)
    sun: int

    def close(self) -> None:
        self.camera.close()


def make_world(width: int = DEFAULT_WIDTH, height: int = DEFAULT_HEIGHT,
               bodies: dict[str, Body] | None = None) -> VisionWorld:
    """Build and compile the dataset world (about a second, renderer included)."""
    bodies = bodies or {name: build_body(load_genome(name)) for name in GENOMES}
    spec = new_world()
    robots = [("eye_", bodies[OBSERVER])]
    add_robot(spec, bodies[OBSERVER], prefix="eye_")
    for i, name in enumerate(GENOMES):
        add_robot(spec, bodies[name], prefix=f"r{i}_", xy=(2.0 * i, -10.0))
        robots.append((f"r{i}_", bodies[name]))
    add_target(spec, xy=(0, -10))
    for i, d in enumerate(DISTRACTORS):
        add_distractor(spec, f"distractor{i}", d.shape, d.size, (0.5, 0.5, 0.5, 1.0),
                       xy=(0.5 * i, -12.0))
    sim = compile_world(spec, robots)
    m = sim.model
    data = mujoco.MjData(m)
    target = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, "target")
    distractors = [(mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, f"distractor{i}"),
                    mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_GEOM, f"distractor{i}/geom"), d)
                   for i, d in enumerate(DISTRACTORS)]
    handles = sim.robots[1:]
    return VisionWorld(
        sim, data, RobotCamera(m, width, height), sim.robots[0],
        subtree_geoms(m, sim.robots[0].root), target, subtree_geoms(m, target), handles,
        [subtree_geoms(m, h.root) for h in handles], [_hinge_qpos(m, h.root) for h in handles],
        distractors, mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_LIGHT, "sun"))


def _hinge_qpos(model: mujoco.MjModel, root: int) -> np.ndarray:
    bodies = set(np.unique(model.geom_bodyid[subtree_geoms(model, root)]).tolist())
    return np.array([model.jnt_qposadr[j] for j in range(model.njnt)
                     if model.jnt_type[j] == mujoco.mjtJoint.mjJNT_HINGE
                     and model.jnt_bodyid[j] in bodies], dtype=int)


def scenes(world: VisionWorld, kind: str, n: int, seed: int,
           split: str = "train") -> Iterator[Scene]:
    """``n`` labelled scenes of ``kind`` ("target" or "robot"), the same for the same seed."""
    if kind not in KIND_STREAM:
        raise ValueError(f"unknown kind {kind!r}")
    rng = np.random.default_rng([seed, KIND_STREAM[kind], SPLITS[split]])
    made = 0
    while made < n:
        scene = _scene(world, kind, rng)
        if scene is not None:
            made += 1
            yield scene


def _scene(world: VisionWorld, kind: str, rng: np.random.Generator) -> Scene | None:
    m, d = world.sim.model, world.data
    _park_all(world)
    _pose_observer(world, rng)
    shadows = _light(world, rng)
    mujoco.mj_kinematics(m, d)
    mujoco.mj_camlight(m, d)
    cam_pos, heading = d.cam_xpos[world.observer.camera], _heading(world)
    taken: list[tuple[float, float]] = []  # angular extents in view, degrees
    positive: np.ndarray | None = None  # geoms of the positive
    alpha = distance = None
    if rng.random() < POSITIVE_SHARE:
        if kind == "target":
            positive, alpha, distance, extent = _place_target(world, rng, cam_pos, heading)
        else:
            positive, alpha, distance, extent = _place_robot(world, rng, cam_pos, heading)
        taken.append(extent)
    _place_clutter(world, kind, rng, cam_pos, heading, taken, positive is None)
    mujoco.mj_kinematics(m, d)
    mujoco.mj_camlight(m, d)
    world.camera.shadows = shadows
    image = world.camera.render(d, world.observer.camera, world.hide)
    box = None
    if positive is not None:
        seg = world.camera.segment(d, world.observer.camera, world.hide)
        rows, cols = np.nonzero(np.isin(seg, positive))
        if len(rows) < 4:  # hidden behind something after all: not a usable scene
            return None
        box = Box(int(cols.min()), int(rows.min()), int(cols.max()) + 1, int(rows.max()) + 1,
                  len(rows))
    return Scene(kind, image, box, alpha, distance, shadows)


def _park_all(world: VisionWorld) -> None:
    """Everything back to rest and out of sight, so no scene depends on the one before."""
    d = world.data
    m = world.sim.model
    d.qpos[:] = m.qpos0
    for i, body in enumerate([world.target, *(b for b, _, _ in world.distractors)]):
        d.mocap_pos[m.body_mocapid[body]] = (0.5 * i, -12.0, PARK_Z)
    for i, h in enumerate(world.robots):
        d.qpos[h.qpos:h.qpos + 7] = (2.0 * i, -10.0, PARK_Z, 1, 0, 0, 0)


def _pose_observer(world: VisionWorld, rng: np.random.Generator) -> None:
    h = world.observer
    m, d = world.sim.model, world.data
    yaw = rng.uniform(-math.pi, math.pi)
    roll, pitch = np.radians(rng.uniform(-MAX_TILT, MAX_TILT, 2))
    q = np.zeros(4)
    mujoco.mju_euler2Quat(q, np.array([roll, pitch, yaw]), "XYZ")
    d.qpos[h.qpos:h.qpos + 3] = (*rng.uniform(-3, 3, 2), m.qpos0[h.qpos + 2])
    d.qpos[h.qpos + 3:h.qpos + 7] = q


def _light(world: VisionWorld, rng: np.random.Generator) -> bool:
    m = world.sim.model
    m.vis.headlight.ambient[:] = rng.uniform(0.12, 0.5)
    m.vis.headlight.diffuse[:] = rng.uniform(0.2, 0.7)
    tint = 1 + rng.uniform(-0.08, 0.08, 3)  # slightly warm or cool sunlight
    m.light_diffuse[world.sun] = np.clip(rng.uniform(0.25, 0.9) * tint, 0, 1)
    elevation, azimuth = math.radians(rng.uniform(25, 90)), rng.uniform(-math.pi, math.pi)
    m.light_dir[world.sun] = (math.cos(elevation) * math.cos(azimuth),
                              math.cos(elevation) * math.sin(azimuth), -math.sin(elevation))
    return bool(rng.random() < 0.5)


def _heading(world: VisionWorld) -> np.ndarray:
    """The camera's horizontal viewing direction (unit, world xy)."""
    forward = -world.data.cam_xmat[world.observer.camera].reshape(3, 3)[:, 2]
    return forward[:2] / np.linalg.norm(forward[:2])


def _at(cam_pos: np.ndarray, heading: np.ndarray, distance: float, bearing: float) -> np.ndarray:
    """The floor point ``distance`` from the camera at ``bearing`` degrees (right positive)."""
    right = np.array([heading[1], -heading[0]])
    b = math.radians(bearing)
    return cam_pos[:2] + distance * (math.cos(b) * heading + math.sin(b) * right)


def camera_angles(world: VisionWorld, points: np.ndarray) -> np.ndarray:
    """Horizontal image angles (degrees) of world points: what the columns measure."""
    d = world.data
    cam = world.observer.camera
    v = (np.atleast_2d(points) - d.cam_xpos[cam]) @ d.cam_xmat[cam].reshape(3, 3)
    return np.degrees(np.arctan2(v[:, 0], -v[:, 2]))


def _box_corners(world: VisionWorld, geoms: np.ndarray) -> np.ndarray:
    m, d = world.sim.model, world.data
    signs = np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)])
    out = []
    for g in geoms:
        rot = d.geom_xmat[g].reshape(3, 3)
        out.append(d.geom_xpos[g] + (signs * m.geom_size[g]) @ rot.T)
    return np.concatenate(out)


def _place_target(world: VisionWorld, rng: np.random.Generator, cam_pos: np.ndarray,
                  heading: np.ndarray) -> tuple[np.ndarray, float, float, tuple[float, float]]:
    m, d = world.sim.model, world.data
    distance = rng.uniform(*TARGET_DISTANCE)
    half = math.degrees(math.asin(TARGET_RADIUS / distance))
    limit = BETA_DEG - half - EDGE_MARGIN
    xy = _at(cam_pos, heading, distance, rng.uniform(-limit, limit))
    d.mocap_pos[m.body_mocapid[world.target]] = (*xy, 0.0)
    mujoco.mj_kinematics(m, d)
    alpha = float(camera_angles(world, np.array([*xy, TARGET_HEIGHT / 2]))[0])
    return world.target_geoms, alpha, distance, (alpha - half, alpha + half)


def _place_robot(world: VisionWorld, rng: np.random.Generator, cam_pos: np.ndarray,
                 heading: np.ndarray) -> tuple[np.ndarray, float, float, tuple[float, float]]:
    m, d = world.sim.model, world.data
    i = int(rng.integers(len(world.robots)))
    h, geoms = world.robots[i], world.robot_geoms[i]
    d.qpos[world.robot_hinges[i]] = rng.uniform(-JOINT_SPREAD, JOINT_SPREAD,
                                                len(world.robot_hinges[i]))
    yaw = rng.uniform(-math.pi, math.pi)
    quat = (math.cos(yaw / 2), 0, 0, math.sin(yaw / 2))
    z = m.qpos0[h.qpos + 2]
    while True:
        distance = rng.uniform(*ROBOT_DISTANCE)
        d.qpos[h.qpos:h.qpos + 7] = (*_at(cam_pos, heading, distance, 0.0), z, *quat)
        mujoco.mj_kinematics(m, d)
        angles = camera_angles(world, _box_corners(world, geoms))
        lo, hi = float(angles.min()), float(angles.max())
        room = (BETA_DEG - EDGE_MARGIN) * 2 - (hi - lo)
        if room > 0:
            break
    # turn the robot about the camera so that its extent lands inside the view
    shift = rng.uniform(-BETA_DEG + EDGE_MARGIN - lo, BETA_DEG - EDGE_MARGIN - hi)
    d.qpos[h.qpos:h.qpos + 2] = _at(cam_pos, heading, distance, shift)
    mujoco.mj_kinematics(m, d)
    angles = camera_angles(world, _box_corners(world, geoms))
    lo, hi = float(angles.min()), float(angles.max())
    return geoms, (lo + hi) / 2, distance, (lo, hi)


def _place_clutter(world: VisionWorld, kind: str, rng: np.random.Generator,
                   cam_pos: np.ndarray, heading: np.ndarray,
                   taken: list[tuple[float, float]], negative_only: bool) -> None:
    """Distractors, and sometimes the other kind's positive, clear of what is in view."""
    m, d = world.sim.model, world.data
    k = int(rng.integers(1 if negative_only else 0, 5))
    picks = list(rng.choice(len(world.distractors), size=k, replace=False))
    confusable = [i for i, (_, _, s) in enumerate(world.distractors)
                  if s.colour in CONFUSABLE[kind]]
    if negative_only and not any(i in confusable for i in picks):
        picks[0] = int(rng.choice(confusable))
    for i in picks:
        body, geom, spec = world.distractors[i]
        m.geom_rgba[geom, :3] = _colour(spec.colour, rng)
        radius = float(np.max(spec.size[:2]) if spec.shape == "box" else spec.size[0])
        for _ in range(10):
            distance = rng.uniform(0.3, 4.5)
            bearing = rng.uniform(-BETA_DEG - 5, BETA_DEG + 5)
            half = math.degrees(math.atan(radius * 1.5 / distance))
            if all(bearing + half + SEPARATION < lo or bearing - half - SEPARATION > hi
                   for lo, hi in taken):
                d.mocap_pos[m.body_mocapid[body]] = (*_at(cam_pos, heading, distance, bearing),
                                                     0.0)
                taken.append((bearing - half, bearing + half))
                break
    # the other kind's object, as a realistic bystander (it has the other colour)
    if rng.random() < 0.3:
        distance, bearing = rng.uniform(1.0, 4.0), rng.uniform(-BETA_DEG, BETA_DEG)
        half = math.degrees(math.atan(0.3 / distance))
        if all(bearing + half + SEPARATION < lo or bearing - half - SEPARATION > hi
               for lo, hi in taken):
            xy = _at(cam_pos, heading, distance, bearing)
            if kind == "robot":
                d.mocap_pos[m.body_mocapid[world.target]] = (*xy, 0.0)
            else:
                h = world.robots[int(rng.integers(len(world.robots)))]
                yaw = rng.uniform(-math.pi, math.pi)
                d.qpos[h.qpos:h.qpos + 7] = (*xy, m.qpos0[h.qpos + 2], math.cos(yaw / 2), 0, 0,
                                             math.sin(yaw / 2))


def _colour(family: str, rng: np.random.Generator) -> tuple[float, float, float]:
    (h0, h1), (s0, s1), (v0, v1) = COLOURS[family]
    return colorsys.hsv_to_rgb((rng.uniform(h0, h1) % 360) / 360, rng.uniform(s0, s1),
                               rng.uniform(v0, v1))
