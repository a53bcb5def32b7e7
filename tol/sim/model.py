"""Morphogenesis, second half: a body becomes a MuJoCo model, built with ``MjSpec``.

Modules that are rigidly attached are fused into one MuJoCo body (as Revolve2 does):
only a hinge starts a new body, so a spider has 9 bodies, not 25. A module never
collides with the one it is attached to (MuJoCo filters parent-child contacts); limbs
touch the ground and each other. Each hinge is driven by a position servo whose torque
is limited to the servo's effort; angles are radians (the compiler is told so).
"""

from __future__ import annotations

import functools
import logging
import math
from dataclasses import dataclass, field
from pathlib import Path

import mujoco
import numpy as np

from tol.body.camera import NAME as CAMERA
from tol.body.camera import NEAR_CLIP, vertical_fov
from tol.body.layout import Body
from tol.core.writing import write_atomic
from tol.genome.graph import kind_of
from tol.sim.physics import DEFAULT_PHYSICS, Physics
from tol.sim.world import FLOOR_FRICTION, Ground, TerrainSettings, ground_of, new_world

_log = logging.getLogger("tol.sim")

# MuJoCo prints instability warnings to stderr; a diverging trial is already recorded
# as failed with its reason, so the warning goes to the log instead (set wherever a model
# is built: every simulation passes through here).
mujoco.set_mju_user_warning(lambda msg: _log.debug("mujoco: %s", msg.strip()))

BLUE = (0.04, 0.26, 0.72)
WHITE = (0.98, 0.98, 0.98)
SPAWN_CLEARANCE = 0.0005  # m between the lowest part and the floor at the start
# Every element named after a module lives in this namescope (after the robot's prefix),
# so no module id can take a name of the builder's own (core, root, camera) or the
# world's (floor, target): a genome may call its modules anything.
MODULE_SCOPE = "module/"


def module_element(prefix: str, module: str) -> str:
    """The name of the elements made for ``module`` (a hinge's link, joint and servo)."""
    return f"{prefix}{MODULE_SCOPE}{module}"


def box_geom(prefix: str, box_index: int, body: Body) -> str:
    """The name of a body's ``box_index``-th box: its module's scope, its part, its index."""
    box = body.boxes[box_index]
    return f"{module_element(prefix, box.module)}/{box.part}/{box_index}"


@dataclass
class RobotHandle:
    """Where one robot lives inside a compiled model."""

    prefix: str
    body: Body
    root: int = -1  # MuJoCo body id of the core
    qpos: int = -1  # address of the free joint in qpos (x, y, z, qw, qx, qy, qz)
    qvel: int = -1
    actuators: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype=int))
    camera: int = -1


@dataclass
class SimModel:
    """A compiled model with handles to its robots."""

    model: mujoco.MjModel
    robots: list[RobotHandle]
    spec: mujoco.MjSpec

    @property
    def robot(self) -> RobotHandle:
        return self.robots[0]


def spawn_height(body: Body, xy: tuple[float, float], yaw: float,
                 ground: Ground | None = None) -> float:
    """Where the core starts so that the body rests just above the surface under it: its
    lowest part ``SPAWN_CLEARANCE`` above the highest ground under its footprint."""
    lowest = min(b.center[2] - b.extents()[2] for b in body.boxes)
    if ground is None:
        return -lowest + SPAWN_CLEARANCE
    corners = np.array([[sx, sy] for sx in (-1, 1) for sy in (-1, 1)])
    points = np.vstack([b.center[:2] + corners * b.extents()[:2] for b in body.boxes])
    c, s = math.cos(yaw), math.sin(yaw)
    points = points @ np.array([[c, s], [-s, c]]) + np.asarray(xy)
    return float(ground.heights(points).max()) - lowest + SPAWN_CLEARANCE


def add_robot(spec: mujoco.MjSpec, body: Body, prefix: str = "",
              xy: tuple[float, float] = (0.0, 0.0), heading: float = math.pi / 2,
              ground: Ground | None = None, contacts: bool = False) -> str:
    """Add a robot to a world spec; its camera faces ``heading`` (radians, from +x). On a
    ``ground`` other than the flat floor it starts resting on the surface under it. With
    ``contacts``, each of its boxes gets a contact sensor against the ground
    (:func:`add_ground_sensors`).

    Returns the name of its core body. Every name the robot adds starts with ``prefix``.
    """
    hw = body.hardware
    yaw = heading - math.pi / 2  # the body is laid out with the camera facing +y
    root = spec.worldbody.add_body(name=f"{prefix}core",
                                   pos=[xy[0], xy[1], spawn_height(body, xy, yaw, ground)],
                                   quat=[math.cos(yaw / 2), 0, 0, math.sin(yaw / 2)])
    root.add_freejoint(name=f"{prefix}root")
    links = {body.core: (root, np.zeros(3))}
    # Joints come in oscillator order; a link's parent may come later, so place lazily.
    pending = list(body.joints)
    while pending:
        rest = []
        for joint in pending:
            if joint.parent_link not in links:
                rest.append(joint)
                continue
            parent, origin = links[joint.parent_link]
            link = parent.add_body(name=module_element(prefix, joint.module),
                                   pos=(joint.position - origin).tolist())
            link.add_joint(name=module_element(prefix, joint.module),
                           type=mujoco.mjtJoint.mjJNT_HINGE,
                           axis=joint.axis.tolist(), range=[-hw.joint_range, hw.joint_range],
                           limited=mujoco.mjtLimited.mjLIMITED_TRUE,
                           damping=hw.joint_damping, armature=hw.joint_armature)
            links[joint.module] = (link, joint.position)
        if len(rest) == len(pending):
            raise ValueError("a joint hangs from a link that does not exist")
        pending = rest
    for i, box in enumerate(body.boxes):
        link, origin = links[box.link]
        color = body.genome.nodes[box.module].get("color")
        if color is None:  # servos are white, the passive parts blue
            color = WHITE if kind_of(body.genome, box.module).joint is not None else BLUE
        quat = np.zeros(4)
        mujoco.mju_mat2Quat(quat, np.ascontiguousarray(box.rot, dtype=float).ravel())
        link.add_geom(name=box_geom(prefix, i, body),
                      type=mujoco.mjtGeom.mjGEOM_BOX, size=(box.size / 2).tolist(),
                      pos=(box.center - origin).tolist(), quat=quat.tolist(), mass=box.mass,
                      rgba=[*color, 1.0], friction=[hw.friction, *FLOOR_FRICTION[1:]])
        if contacts:
            add_ground_sensor(spec, box_geom(prefix, i, body))
    # On the core's camera face, which looks North (+y).
    half = next(b for b in body.boxes if b.module == body.core).extents()[1]
    root.add_camera(name=f"{prefix}{CAMERA}", pos=[0, half + 0.001, 0],
                    xyaxes=[1, 0, 0, 0, 0, 1], fovy=vertical_fov())
    for joint in body.joints:
        act = spec.add_actuator(name=module_element(prefix, joint.module),
                                target=module_element(prefix, joint.module),
                                trntype=mujoco.mjtTrn.mjTRN_JOINT)
        act.set_to_position(kp=hw.servo_kp)
        act.ctrlrange = [-hw.joint_range, hw.joint_range]
        act.ctrllimited = mujoco.mjtLimited.mjLIMITED_TRUE
        act.forcerange = [-hw.servo_effort, hw.servo_effort]
        act.forcelimited = mujoco.mjtLimited.mjLIMITED_TRUE
    return f"{prefix}core"


# What an exported model must keep of the one tol simulates: its sizes, and per element
# the numbers the physics reads
SAME_SIZES = ("nq", "nv", "nu", "nbody", "njnt", "ngeom", "nsensor", "nhfield")
SAME_ARRAYS = ("body_mass", "body_pos", "geom_size", "geom_pos", "jnt_range", "opt.timestep")


def export_mjcf(body: Body, world: TerrainSettings | None, path: str | Path) -> Path:
    """The body in its world as an MJCF file that loads on its own in MuJoCo and compiles
    back to the model tol simulates (the same sizes and masses, positions, geom sizes and
    joint ranges: checked before it is written, atomically)."""
    sim = build_model(body, world=world)
    xml = sim.spec.to_xml()
    loaded = mujoco.MjModel.from_xml_string(xml)  # what we write must load on its own
    if (name := model_difference(sim.model, loaded)) is not None:
        raise RuntimeError(f"the MJCF of {body.name} compiles to another model ({name})")
    return write_atomic(path, xml)


def model_difference(a: mujoco.MjModel, b: mujoco.MjModel) -> str | None:
    """The first of :data:`SAME_SIZES` and :data:`SAME_ARRAYS` in which two models differ
    (to a millionth), or None."""
    for name in SAME_SIZES + SAME_ARRAYS:
        x, y = (functools.reduce(getattr, name.split("."), m) for m in (a, b))
        if np.shape(x) != np.shape(y) or not np.allclose(x, y, rtol=1e-6, atol=1e-9):
            return name
    return None


# A ground sensor's data: how many contacts, then the ground's net force on the box
GROUND_DATA = (mujoco.mjtConDataField.mjCONDATA_FOUND, mujoco.mjtConDataField.mjCONDATA_FORCE)
GROUND_SUFFIX = "/ground"


def add_ground_sensor(spec: mujoco.MjSpec, geom: str) -> None:
    """A contact sensor between the world body (the floor and the terrain: every geom of
    the world itself) and one box: the number of contact points and the net force the
    ground exerts on the box, in the world frame (MuJoCo's ``netforce`` reduction), so z
    is positive where the box bears weight. Sensors do not change the physics."""
    spec.add_sensor(name=f"{geom}{GROUND_SUFFIX}", type=mujoco.mjtSensor.mjSENS_CONTACT,
                    objtype=mujoco.mjtObj.mjOBJ_BODY, objname="world",
                    reftype=mujoco.mjtObj.mjOBJ_GEOM, refname=geom,
                    intprm=[sum(1 << int(f) for f in GROUND_DATA), 3, 1])  # 3: netforce; 1 slot


def compile_world(spec: mujoco.MjSpec, robots: list[tuple[str, Body]]) -> SimModel:
    """Compile a spec and find each robot's parts by its prefix."""
    model = spec.compile()
    model.vis.map.znear = NEAR_CLIP / model.stat.extent  # znear is relative to the extent
    handles = []
    for prefix, body in robots:
        h = RobotHandle(prefix, body)
        h.root = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, f"{prefix}core")
        jnt = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, f"{prefix}root")
        h.qpos, h.qvel = int(model.jnt_qposadr[jnt]), int(model.jnt_dofadr[jnt])
        h.actuators = np.array([mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_ACTUATOR,
                                                  module_element(prefix, j.module))
                                for j in body.joints], dtype=int)
        h.camera = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_CAMERA, f"{prefix}{CAMERA}")
        handles.append(h)
    return SimModel(model, handles, spec)


def build_model(body: Body, physics: Physics = DEFAULT_PHYSICS,
                world: TerrainSettings | None = None, contacts: bool = False) -> SimModel:
    """A world (its terrain from ``world``) with one robot at the origin, its camera facing
    North (+y), resting on the ground; with ``contacts``, sensing its ground contacts."""
    spec = new_world(physics, world)
    add_robot(spec, body, ground=ground_of(world), contacts=contacts)
    return compile_world(spec, [("", body)])
