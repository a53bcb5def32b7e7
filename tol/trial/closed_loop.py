"""Closed-loop trials: sensors steer the CPG between controller updates.

The oscillators run open loop (sen only scales their output), so each robot's
tanh(x) sequence is computed up front; at every controller step a sensor gives the
angle alpha to the target, the steering memory fills the gaps (keep the last angle;
before the first sighting turn with alpha = +-beta/2), d_p(alpha) scales the left or
right joints, and MuJoCo steps in C until the next update. Scripted movers (mocap
bodies: a target, a wheeled robot) are placed at every update too.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Protocol

import mujoco
import numpy as np

from tol.brain.steering import BETA_DEG, steering_scale
from tol.sim.model import RobotHandle, SimModel


class Sensor(Protocol):
    """Gives the angle to the target in degrees (negative left), or None if not seen."""

    def __call__(self, model: mujoco.MjModel, data: mujoco.MjData,
                 robot: RobotHandle) -> float | None: ...


def bearing(data: mujoco.MjData, robot: RobotHandle, point: np.ndarray,
            origin: np.ndarray | None = None) -> float:
    """Angle in degrees from the robot's heading to ``point``, positive to the right,
    seen from ``origin`` (default: the core's centre)."""
    origin = data.xpos[robot.root, :2] if origin is None else np.asarray(origin)[:2]
    heading = data.xmat[robot.root].reshape(3, 3)[:2, 1]  # the camera looks along body +y
    v = np.asarray(point[:2]) - origin
    cross = heading[0] * v[1] - heading[1] * v[0]  # > 0 when the point is to the left
    return -math.degrees(math.atan2(cross, float(heading @ v)))


@dataclass
class OracleSensor:
    """The geometric angle to a body, from the simulator's state, seen from the camera
    (at the core's front face, as the real camera is).

    With ``fov_limited`` it sees only what the camera would (|alpha| <= beta), so the
    steering memory behaves as with the camera.
    """

    target_body: int
    beta_deg: float = BETA_DEG
    fov_limited: bool = True

    def __call__(self, model: mujoco.MjModel, data: mujoco.MjData,
                 robot: RobotHandle) -> float | None:
        eye = data.cam_xpos[robot.camera] if robot.camera >= 0 else None
        alpha = bearing(data, robot, data.xpos[self.target_body], eye)
        if self.fov_limited and abs(alpha) > self.beta_deg:
            return None
        return alpha


@dataclass
class SlowSensor:
    """A sensor read every ``every`` controller steps, each reading acted on ``every``
    steps after it was taken: a camera slower than the controller (a Raspberry Pi camera
    at 5 Hz under a 20-Hz CPG gives ``every`` = 4) whose frame is ready at the next one.
    Until the first frame arrives it reports nothing."""

    sensor: Sensor
    every: int
    _step: int = 0
    _taken: float | None = None
    _ready: float | None = None

    def __call__(self, model: mujoco.MjModel, data: mujoco.MjData,
                 robot: RobotHandle) -> float | None:
        if self._step % self.every == 0:
            self._ready, self._taken = self._taken, self.sensor(model, data, robot)
        self._step += 1
        return self._ready


@dataclass
class SteeringMemory:
    """What alpha the robot acts on when the sensor sees nothing."""

    beta_deg: float = BETA_DEG
    search: int = 1  # +1: turn right (alpha = +beta/2) until the first sighting; -1: left
    alpha: float | None = None

    def update(self, seen: float | None) -> float:
        if seen is not None:
            self.alpha = float(np.clip(seen, -self.beta_deg, self.beta_deg))
        if self.alpha is None:
            return self.search * self.beta_deg / 2
        return self.alpha


@dataclass
class Agent:
    """One robot in a closed-loop run: its servos, its CPG output, its eyes."""

    handle: RobotHandle
    outputs: np.ndarray  # (n_controls, n_joints): the brain's targets per controller step
    sides: np.ndarray  # -1 left, 0 middle, +1 right per joint
    joint_range: float
    sensor: Sensor | None = None
    memory: SteeringMemory = field(default_factory=SteeringMemory)


def make_agent(handle: RobotHandle, body, params: np.ndarray, config,
               sensor: Sensor | None = None, memory: SteeringMemory | None = None) -> Agent:
    """An agent for a robot of ``body`` with these weights (unit cube) and trial settings."""
    from tol.brain.brains import resolve_brain

    outputs = resolve_brain(config.brain).outputs(body, params, config, config.n_controls)[0]
    sides = np.array([j.sign for j in body.joints], dtype=int)
    return Agent(handle, outputs, sides, body.hardware.joint_range, sensor,
                 memory or SteeringMemory())


@dataclass
class Mover:
    """A mocap body that follows a scripted path ``path(t) -> (x, y)``."""

    body: int
    path: Callable[[float], tuple[float, float]]
    height: float = 0.0


@dataclass
class Recording:
    """Sampled states of a closed-loop run, t = 0 included."""

    times: np.ndarray  # (T,)
    qpos: list[np.ndarray]  # per agent: (T, 7) free-joint state of the core
    alpha: list[np.ndarray]  # per agent: (T,) the angle acted on (NaN at t = 0)
    seen: list[np.ndarray]  # per agent: (T,) whether the sensor saw the target
    movers: list[np.ndarray]  # per mover: (T, 2)
    wall_seconds: float


def run_closed_loop(sim: SimModel, agents: list[Agent], steps_per_control: int,
                    control_hz: float, movers: list[Mover] | None = None,
                    on_step: Callable[[mujoco.MjData, int], None] | None = None,
                    until: Callable[[mujoco.MjData], bool] | None = None,
                    on_start: Callable[[mujoco.MjData], None] | None = None) -> Recording:
    """Run all agents for as many controller steps as their outputs have.

    ``on_start(data)`` sees the start (t = 0), ``on_step(data, k)`` the state after each
    controller step; ``until(data)`` ends the run early (a target reached, say); the
    recording stops there.
    """
    start = time.perf_counter()
    model = sim.model
    movers = movers or []
    data = mujoco.MjData(model)
    mujoco.mj_resetData(model, data)
    for mover in movers:
        _place(model, data, mover, 0.0)
    mujoco.mj_forward(model, data)
    if on_start is not None:
        on_start(data)
    n = min(len(a.outputs) for a in agents)
    times = np.arange(n + 1) / control_hz
    qpos = [np.empty((n + 1, 7)) for _ in agents]
    alpha = [np.full(n + 1, np.nan) for _ in agents]
    seen = [np.zeros(n + 1, dtype=bool) for _ in agents]
    paths = [np.empty((n + 1, 2)) for _ in movers]
    _record(data, agents, movers, qpos, paths, 0)
    for k in range(n):
        for mover in movers:
            _place(model, data, mover, k / control_hz)
        for i, agent in enumerate(agents):
            if agent.sensor is None:
                a = 0.0
            else:
                s = agent.sensor(model, data, agent.handle)
                seen[i][k + 1] = s is not None
                a = agent.memory.update(s)
            alpha[i][k + 1] = a
            scale = steering_scale(a, agent.sides)
            data.ctrl[agent.handle.actuators] = agent.joint_range * scale * agent.outputs[k]
        mujoco.mj_step(model, data, nstep=steps_per_control)
        if on_step is not None:
            on_step(data, k)
        _record(data, agents, movers, qpos, paths, k + 1)
        if until is not None and until(data):
            n = k + 1
            break
    cut = slice(0, n + 1)
    return Recording(times[cut], [q[cut] for q in qpos], [a[cut] for a in alpha],
                     [s[cut] for s in seen], [p[cut] for p in paths],
                     time.perf_counter() - start)


def _place(model: mujoco.MjModel, data: mujoco.MjData, mover: Mover, t: float) -> None:
    x, y = mover.path(t)
    data.mocap_pos[model.body_mocapid[mover.body]] = (x, y, mover.height)


def _record(data: mujoco.MjData, agents: list[Agent], movers: list[Mover],
            qpos: list[np.ndarray], paths: list[np.ndarray], k: int) -> None:
    for i, agent in enumerate(agents):
        a = agent.handle.qpos
        qpos[i][k] = data.qpos[a:a + 7]
    for j, mover in enumerate(movers):
        paths[j][k] = data.xpos[mover.body, :2]
