"""A trial recorded for watching: the pose of every moving body at a steady frame rate,
the geometry it is drawn with, the core's path and the fitness as it accrues.

The trial is the one that was scored: :meth:`tol.trial.evaluate.Evaluator.replay` runs the
same C rollout as learning did, and the frames are read from its per-step states (one
every ``stride`` physics steps), so what a replay page draws is what the stored fitness
came from, and its replayed fitness is printed beside the stored one.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import mujoco
import numpy as np

from tol.body.layout import Body
from tol.core.errors import InputError
from tol.learn.config import RunConfig
from tol.trial.evaluate import Evaluator, Replayed
from tol.view import DEFAULT_FPS, MAX_FPS

RUNNING_POINTS = 120  # moments at which the fitness so far is scored
HIDDEN_GROUP = 3  # MuJoCo's viewer shows geom groups 0-2 by default; tol's pages too


@dataclass(frozen=True)
class Geom:
    """One visible geom as the page draws it: its MuJoCo type name, size (MuJoCo's
    ``geom_size``), colour (RGBA) and pose: in its body's frame when ``body`` is the index
    of a moving body, in the world when ``body`` is -1. ``extra`` holds what a type needs
    beyond that (a height field's samples, a mesh's vertices and faces, a checker's tile)."""

    type: str
    size: tuple[float, float, float]
    rgba: tuple[float, float, float, float]
    body: int
    pos: tuple[float, float, float]
    quat: tuple[float, float, float, float]  # (w, x, y, z), as MuJoCo
    extra: dict[str, Any]


@dataclass(frozen=True)
class Recording:
    """A run ready to draw: ``positions`` (F, B, 3) and ``quats`` (F, B, 4, w first)
    of the B moving bodies at F frames ``1 / fps`` s apart from t = 0; ``core`` is the
    index of the (first) robot's core among them; ``running`` the (time, fitness so far)
    pairs; ``fitness`` the replayed fitness (None: failed, or a run without one)."""

    title: str
    fps: float
    stride: int
    timestep: float
    positions: np.ndarray
    quats: np.ndarray
    core: int
    geoms: tuple[Geom, ...]
    running: tuple[tuple[float, float], ...]
    fitness: float | None
    failure: str | None
    target_angle: float | None
    task: str

    @property
    def frames(self) -> int:
        return len(self.positions)

    @property
    def duration(self) -> float:
        return (self.frames - 1) / self.fps


def check_fps(fps: float) -> float:
    """A frame rate above 0 and at most :data:`MAX_FPS`, else one line."""
    if not (isinstance(fps, int | float) and math.isfinite(fps) and 0 < fps <= MAX_FPS):
        raise InputError(f"--fps: a frame rate above 0 and at most {MAX_FPS:g}, got {fps!r}")
    return float(fps)


class Poses:
    """The poses of a model's moving bodies (those with a joint above them, and mocap
    bodies such as a target that scripts move), captured frame by frame."""

    def __init__(self, model: mujoco.MjModel) -> None:
        self.model = model
        self.bodies = [b for b in range(1, model.nbody)
                       if model.body_weldid[b] != 0 or model.body_mocapid[b] >= 0]
        self.index = {b: i for i, b in enumerate(self.bodies)}
        self.positions: list[np.ndarray] = []
        self.quats: list[np.ndarray] = []
        self.last: mujoco.MjData | None = None  # the data last captured

    def capture(self, data: mujoco.MjData, step: int | None = None) -> None:
        """The poses in ``data`` now (its kinematics computed)."""
        self.last = data
        self.positions.append(data.xpos[self.bodies].copy())
        self.quats.append(data.xquat[self.bodies].copy())

    def geoms(self, data: mujoco.MjData) -> tuple[Geom, ...]:
        """The visible geoms, static ones where ``data`` has them."""
        return tuple(g for g in (_geom(self.model, data, i, self.index)
                                 for i in range(self.model.ngeom)) if g is not None)

    def recording(self, data: mujoco.MjData, title: str, fps: float, stride: int,
                  core_body: int, task: str, fitness: float | None = None,
                  failure: str | None = None, target_angle: float | None = None,
                  running: tuple[tuple[float, float], ...] = ()) -> Recording:
        return Recording(title, fps, stride, float(self.model.opt.timestep),
                         np.array(self.positions), np.array(self.quats),
                         self.index[core_body], self.geoms(data), running, fitness, failure,
                         target_angle, task)


def record_trial(body: Body, params: np.ndarray, run: RunConfig,
                 fps: float = DEFAULT_FPS) -> Recording:
    """Replay one controller's trial in its world and record it at about ``fps`` frames a
    second (exactly one frame every ``stride`` physics steps: the page states the rate)."""
    fps = check_fps(fps)
    evaluator = Evaluator(body, run.learning.trial, world=run.world)
    replayed = evaluator.replay(params)
    model = replayed.scene.sim.model
    dt = float(model.opt.timestep)
    stride = max(1, round(1.0 / (fps * dt)))
    states = np.vstack([replayed.scene.initial[None, :], replayed.states[stride - 1::stride]])
    data = mujoco.MjData(model)
    poses = Poses(model)
    for state in states:
        data.qpos[:] = state[1: 1 + model.nq]
        mujoco.mj_kinematics(model, data)
        poses.capture(data)
    data.qpos[:] = replayed.scene.initial[1: 1 + model.nq]
    mujoco.mj_kinematics(model, data)
    result = replayed.result
    return poses.recording(data, body.name, 1.0 / (stride * dt), stride,
                           replayed.scene.sim.robot.root, run.world.task,
                           None if result.failed else result.value, result.failure,
                           float(run.world.target_angle),
                           running_fitness(evaluator, replayed))


def running_fitness(evaluator: Evaluator, replayed: Replayed
                    ) -> tuple[tuple[float, float], ...]:
    """The fitness of the trial so far at evenly spaced moments (the task scoring each
    prefix of the samples); moments where the task cannot score a prefix are left out."""
    sampled, ground = replayed.sampled, replayed.scene.ground
    n = len(sampled.times)
    out = []
    for end in np.unique(np.linspace(2, n, min(RUNNING_POINTS, n - 1)).round().astype(int)):
        result = evaluator.score(sampled, ground, int(end))
        if result.failure is None:
            out.append((float(sampled.times[end - 1] - sampled.times[0]), float(result.value)))
    return tuple(out)


def _geom(model: mujoco.MjModel, data: mujoco.MjData, i: int,
          moving: dict[int, int]) -> Geom | None:
    """Geom ``i`` as the page draws it, or None if it is not shown (invisible, in a hidden
    group, or of a type the page does not draw)."""
    kind = mujoco.mjtGeom(model.geom_type[i]).name.removeprefix("mjGEOM_").lower()
    rgba = model.geom_rgba[i].copy()
    extra: dict[str, Any] = {}
    if (mat := model.geom_matid[i]) >= 0:
        rgba = model.mat_rgba[mat].copy() if np.allclose(rgba, (0.5, 0.5, 0.5, 1)) else rgba
        if (tex := model.mat_texid[mat].max()) >= 0:  # the floor's and terrains' checker
            extra["checker"] = _two_colours(model, int(tex), rgba)
            repeat = model.mat_texrepeat[mat]
            uniform = bool(model.mat_texuniform[mat])
            extent = 2 * model.geom_size[i, :2] if kind == "plane" else \
                2 * model.hfield_size[model.geom_dataid[i], :2] if kind == "hfield" else None
            if extent is not None:
                extra["tile"] = [float(v) for v in (1 / repeat if uniform else extent / repeat)]
    if rgba[3] == 0 or model.geom_group[i] >= HIDDEN_GROUP or kind not in DRAWN:
        return None
    body = int(model.geom_bodyid[i])
    if body in moving:
        pos, quat = model.geom_pos[i], model.geom_quat[i]
    else:
        pos, quat = data.geom_xpos[i], np.empty(4)
        mujoco.mju_mat2Quat(quat, data.geom_xmat[i])
    if kind == "hfield":
        h = model.geom_dataid[i]
        rows, cols = int(model.hfield_nrow[h]), int(model.hfield_ncol[h])
        adr = int(model.hfield_adr[h])
        extra |= {"rows": rows, "cols": cols, "hsize": [float(v) for v in model.hfield_size[h]],
                  "heights": model.hfield_data[adr: adr + rows * cols].astype(np.float32)}
    elif kind == "mesh":
        m = model.geom_dataid[i]
        v0, nv = int(model.mesh_vertadr[m]), int(model.mesh_vertnum[m])
        f0, nf = int(model.mesh_faceadr[m]), int(model.mesh_facenum[m])
        extra |= {"vertices": model.mesh_vert[v0: v0 + nv].astype(np.float32).ravel(),
                  "faces": model.mesh_face[f0: f0 + nf].astype(np.uint32).ravel()}
    return Geom(kind, tuple(float(v) for v in model.geom_size[i]),
                tuple(float(v) for v in rgba), moving.get(body, -1),
                tuple(float(v) for v in pos), tuple(float(v) for v in quat), extra)


def _two_colours(model: mujoco.MjModel, tex: int, rgba: np.ndarray) -> list[list[float]]:
    """A checker texture's two colours (its first pixel and the one half a row on), as
    the material tints them."""
    w, channels, adr = int(model.tex_width[tex]), int(model.tex_nchannel[tex]), \
        int(model.tex_adr[tex])
    pixel = [model.tex_data[adr + i * channels: adr + i * channels + 3] / 255 for i in (0, w // 2)]
    return [[float(v) for v in p * rgba[:3]] for p in pixel]


DRAWN = ("plane", "hfield", "sphere", "capsule", "ellipsoid", "cylinder", "box", "mesh")
