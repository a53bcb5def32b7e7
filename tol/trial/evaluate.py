"""Evaluating parameter vectors of one body: open-loop trials in C, batched across threads.

An :class:`Evaluator` compiles the body's model once and then scores batches: the CPG
outputs of the whole batch are computed up front (the oscillators do not depend on the
sensors), expanded to one control per physics step, and handed to ``mujoco.rollout``,
which steps every trial in C on a pool of threads. No Python runs per physics step.
"""

from __future__ import annotations

import time
from collections.abc import Sequence
from dataclasses import dataclass, replace
from typing import Any

import mujoco
import numpy as np
from mujoco import rollout

from tol.body.layout import Body
from tol.brain.brains import resolve_brain
from tol.core.errors import InputError
from tol.sim.model import GROUND_SUFFIX, SimModel, box_geom, build_model
from tol.sim.world import Ground, ground_of
from tol.trial.config import TrialConfig, WorldConfig
from tol.trial.result import MAX_HEIGHT, TrialResult, divergence, heading_from_quat
from tol.trial.task import Task, TaskError, TrialRecord, resolve_task

STATE = mujoco.mjtState.mjSTATE_FULLPHYSICS  # what rollouts record and restore


class ParameterError(InputError):
    """Parameter vectors that a body's brain cannot take."""


def check_params(params: np.ndarray, n: int) -> np.ndarray:
    """A (batch, n) float array inside the unit cube, or a clear error."""
    p = np.asarray(params, dtype=float)
    if p.ndim == 1:
        p = p[None, :]
    if p.ndim != 2 or p.shape[1] != n:
        raise ParameterError(f"expected {n} weights per controller, got shape {p.shape}")
    if not np.isfinite(p).all():
        raise ParameterError("weights contain NaN or infinity")
    if (p < 0).any() or (p > 1).any():
        raise ParameterError("weights must lie in the unit cube [0, 1]")
    return p


@dataclass
class Scene:
    """The body compiled into one world: the model, a data per thread, the start state."""

    sim: SimModel
    ground: Ground
    datas: list[mujoco.MjData]
    initial: np.ndarray


SCENES_KEPT = 4  # compiled worlds an evaluator keeps (terrains resampled per trial)


@dataclass(frozen=True)
class Sampled:
    """A trial at the controller's rate, t = 0 first: the times, the core's free-joint
    state (x, y, z, qw, qx, qy, qz) and what the task asked for beyond it."""

    times: np.ndarray
    qpos: np.ndarray
    recorded: dict[str, Any]


@dataclass(frozen=True)
class Replayed:
    """One trial replayed: its scene, the full physics state after every step
    (``mjSTATE_FULLPHYSICS``: time first), its samples and its result."""

    scene: Scene
    states: np.ndarray
    sampled: Sampled
    result: TrialResult


class Evaluator:
    """Scores controllers of one body; reuse it for every batch of that body."""

    def __init__(self, body: Body, config: TrialConfig | None = None, threads: int = 1,
                 world: WorldConfig | None = None) -> None:
        self.body = body
        self.config = config or TrialConfig()
        self.world = world or WorldConfig()
        self.task = resolve_task(self.world.task)
        self.brain = resolve_brain(self.config.brain)
        self._n_params = self.brain.n_params(body)
        self.threads = max(1, int(threads))
        self._scenes: dict[int, Scene] = {}
        self.sim: SimModel = self.scene(self.world.terrain_seed).sim
        self.last_physics_seconds = 0.0  # wall time of the C rollout in the last evaluate

    def scene(self, terrain_seed: int) -> Scene:
        """The body on the world's terrain drawn with this seed (compiled once)."""
        if terrain_seed not in self._scenes:
            if len(self._scenes) >= SCENES_KEPT:
                self._scenes.pop(next(iter(self._scenes)))
            world = replace(self.world, terrain_seed=terrain_seed)
            sim = build_model(self.body, self.config.physics, world,
                              contacts=self.task.takes_contacts)
            datas = [mujoco.MjData(sim.model) for _ in range(self.threads)]
            mujoco.mj_resetData(sim.model, datas[0])
            mujoco.mj_forward(sim.model, datas[0])
            initial = np.empty(mujoco.mj_stateSize(sim.model, STATE))
            mujoco.mj_getState(sim.model, datas[0], initial, STATE)
            self._scenes[terrain_seed] = Scene(sim, ground_of(world), datas, initial)
        return self._scenes[terrain_seed]

    @property
    def n_params(self) -> int:
        return self._n_params

    def controls(self, params: np.ndarray) -> np.ndarray:
        """Servo targets per controller step for a batch: (batch, n_controls, n_joints)."""
        out = self.brain.outputs(self.body, params, self.config, self.config.n_controls)
        return out * self.body.hardware.joint_range

    def evaluate(self, params: np.ndarray | Sequence[Sequence[float]],
                 terrain_seeds: Sequence[int] | None = None) -> list[TrialResult]:
        """Run one open-loop trial per row of ``params`` (unit cube) and score each; with
        ``terrain_seeds``, row i runs on the terrain drawn with seed i (the trials of one
        seed batched together)."""
        start = time.perf_counter()
        p = check_params(params, self.n_params)
        cfg = self.config
        seeds = [self.world.terrain_seed] * len(p) if terrain_seeds is None else \
            [int(v) for v in terrain_seeds]
        per_step = np.repeat(self.controls(p), cfg.steps_per_control, axis=1)
        results: list[TrialResult | None] = [None] * len(p)
        physics = 0.0
        for seed in dict.fromkeys(seeds):
            rows = [i for i, v in enumerate(seeds) if v == seed]
            scene = self.scene(seed)
            t = time.perf_counter()
            controls = per_step if len(rows) == len(p) else per_step[rows]
            states, sensed = rollout.rollout(scene.sim.model, scene.datas, scene.initial,
                                             controls, persistent_pool=self.threads > 1)
            physics += time.perf_counter() - t
            for k, i in enumerate(rows):
                sampled = self._sampled(scene, states[k], sensed[k], controls[k])
                results[i] = self._result(scene, sampled, seed)
        self.last_physics_seconds = physics
        wall = (time.perf_counter() - start) / len(p)
        for r in results:
            r.wall_seconds = wall
        return results  # type: ignore[return-value]

    def replay(self, params: np.ndarray) -> Replayed:
        """One trial of one controller on the world's terrain, with the full physics state
        after every step: what a 3-D replay draws is the trial that was scored (the same
        rollout as :meth:`evaluate`, so the same fitness to the last digit)."""
        start = time.perf_counter()
        p = check_params(params, self.n_params)[:1]
        seed = self.world.terrain_seed
        scene = self.scene(seed)
        controls = np.repeat(self.controls(p), self.config.steps_per_control, axis=1)
        states, sensed = rollout.rollout(scene.sim.model, scene.datas[:1], scene.initial,
                                         controls)
        sampled = self._sampled(scene, states[0], sensed[0], controls[0])
        result = self._result(scene, sampled, seed)
        result.wall_seconds = time.perf_counter() - start
        return Replayed(scene, states[0], sampled, result)

    def _sampled(self, scene: Scene, states: np.ndarray, sensed: np.ndarray,
                 controls: np.ndarray) -> Sampled:
        spc = self.config.steps_per_control
        h = scene.sim.robot
        # state columns: time, then qpos; sample at every controller step, t = 0 included
        samples = np.vstack([scene.initial[None, :], states[spc - 1::spc]])
        qpos = samples[:, 1 + h.qpos: 1 + h.qpos + 7]
        record = hinge_record(scene.sim, samples, controls[::spc]) if self.task.takes_record \
            else {}
        if self.task.takes_contacts:
            record |= contact_record(scene.sim, sensed[::spc],
                                     final_sensors(scene, states[-1]))
        return Sampled(samples[:, 0], qpos, record)

    def score(self, sampled: Sampled, ground: Ground, upto: int | None = None) -> TrialResult:
        """The trial of these samples scored by the task; with ``upto``, only its first
        ``upto`` samples (the fitness so far, for a replay's running fitness)."""
        end = len(sampled.times) if upto is None else upto
        cut = {k: v if isinstance(v, tuple) else v[:end] for k, v in sampled.recorded.items()}
        return finish(sampled.times[:end], sampled.qpos[:end], self.task, self.world, ground,
                      0.0, recorded=cut)

    def _result(self, scene: Scene, sampled: Sampled, seed: int) -> TrialResult:
        result = self.score(sampled, scene.ground)
        result.world_seed = None if scene.ground.flat else seed
        return result


def hinge_record(sim: SimModel, samples: np.ndarray, periods: np.ndarray
                 ) -> dict[str, np.ndarray]:
    """The hinges' part of a trial record from sampled full-physics states (time, qpos,
    qvel, ...) and the servo targets of each control period: angles, speeds, the target in
    effect at each sample (the first period's at t = 0) and the servo torque MuJoCo
    computes from them (gain x target + bias0 + bias1 x angle + bias2 x speed, clipped to
    the force range)."""
    model, acts = sim.model, sim.robot.actuators
    joint = model.actuator_trnid[acts, 0]
    q = samples[:, 1 + model.jnt_qposadr[joint]]
    qd = samples[:, 1 + model.nq + model.jnt_dofadr[joint]]
    target = periods[np.r_[0, np.arange(len(samples) - 1)]]
    gain, bias = model.actuator_gainprm[acts, 0], model.actuator_biasprm[acts, :3]
    force = gain * target + bias[:, 0] + bias[:, 1] * q + bias[:, 2] * qd
    lo, hi = model.actuator_forcerange[acts, 0], model.actuator_forcerange[acts, 1]
    force = np.where(model.actuator_forcelimited[acts] > 0, np.clip(force, lo, hi), force)
    return {"joints": q, "joint_velocities": qd, "targets": target, "forces": force}


def final_sensors(scene: Scene, state: np.ndarray) -> np.ndarray:
    """The sensors of the last sampled state. A rollout's sensor rows are computed at the
    start of each physics step (from the state before it), so the samples at t = 0, one
    control period, ... take the rows of the steps that start there, and the end of the
    trial, where no step starts, is computed here from its state."""
    data = scene.datas[0]
    mujoco.mj_setState(scene.sim.model, data, state, STATE)
    mujoco.mj_forward(scene.sim.model, data)
    return data.sensordata.copy()


def contact_record(sim: SimModel, rows: np.ndarray, last: np.ndarray
                   ) -> dict[str, Any]:
    """The ground-contact part of a trial record from the ground sensors' rows at the
    samples (all but the last) and at the last: per module, in the order of its first box
    (``modules``), the number of contact points (``contacts``, (T, m)) and the ground's
    net force on it in the world frame (``ground_forces``, (T, m, 3) N)."""
    model, prefix = sim.model, sim.robot.prefix
    data = np.vstack([rows, last[None, :]])
    body = sim.robot.body
    modules = tuple(dict.fromkeys(box.module for box in body.boxes))
    column = {m: j for j, m in enumerate(modules)}
    sensors = {f"{box_geom(prefix, i, body)}{GROUND_SUFFIX}": column[box.module]
               for i, box in enumerate(body.boxes)}  # the name says whose, never parsed
    contacts = np.zeros((len(data), len(modules)))
    forces = np.zeros((len(data), len(modules), 3))
    for i in range(model.nsensor):
        j = sensors.get(model.sensor(i).name)
        if j is None:
            continue
        adr = model.sensor_adr[i]
        contacts[:, j] += data[:, adr]
        forces[:, j] += data[:, adr + 1: adr + 4]
    return {"modules": modules, "contacts": contacts.astype(int), "ground_forces": forces}


def finish(times: np.ndarray, qpos: np.ndarray, task: Task, world: WorldConfig,
           ground: Ground, wall: float, failure: str | None = None,
           recorded: dict[str, Any] | None = None) -> TrialResult:
    """Turn sampled free-joint states into a trial scored by ``task`` (or failed);
    ``recorded``: what the task asked for beyond the core's path (the hinges,
    :func:`hinge_record`; the ground contacts, :func:`contact_record`)."""
    xy, z = qpos[:, :2].copy(), qpos[:, 2].copy()
    heading = heading_from_quat(qpos[:, 3:7])
    failure = failure or divergence(times, xy, z, _ground_under(ground, xy, z))
    sim = round(float(times[-1] - times[0]), 9)  # MuJoCo sums its timesteps in floating point
    score, broken = None, False
    if not failure:
        record = TrialRecord(times.copy(), np.column_stack([xy, z]) - np.array([*xy[0], z[0]]),
                             qpos[:, 3:7].copy(), heading.copy(), world.target_angle,
                             **(recorded or {}))
        try:
            score = task(record)
        except TaskError as e:
            failure, broken = str(e), True
    return TrialResult(times, xy, z, heading, score, sim, wall, failure, broken)


def _ground_under(ground: Ground, xy: np.ndarray, z: np.ndarray) -> np.ndarray | None:
    """The ground's height under the samples that could be too high above it (rays are
    cast only there: none on the flat floor, few on any other)."""
    if ground.flat:
        return None
    heights = np.full(len(z), ground.lowest)
    near = np.isfinite(z) & (z > MAX_HEIGHT + ground.lowest)
    if near.any():
        heights[near] = ground.heights(xy[near])
    return heights
