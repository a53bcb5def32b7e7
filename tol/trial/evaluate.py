"""Evaluating parameter vectors of one body: open-loop trials in C, batched across threads.

An :class:`Evaluator` compiles the body's model once and then scores batches: the CPG
outputs of the whole batch are computed up front (the oscillators do not depend on the
sensors), expanded to one control per physics step, and handed to ``mujoco.rollout``,
which steps every trial in C on a pool of threads. No Python runs per physics step.
"""

from __future__ import annotations

import time
from collections.abc import Sequence

import mujoco
import numpy as np
from mujoco import rollout

from tol.body.layout import Body
from tol.brain.cpg import CPGNetwork
from tol.errors import InputError
from tol.sim.model import SimModel, build_model
from tol.sim.world import Ground, ground_of
from tol.trial.config import TrialConfig, WorldConfig
from tol.trial.result import MAX_HEIGHT, TrialResult, divergence, heading_from_quat
from tol.trial.task import Task, TaskError, resolve_task

_STATE = mujoco.mjtState.mjSTATE_FULLPHYSICS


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


class Evaluator:
    """Scores controllers of one body; reuse it for every batch of that body."""

    def __init__(self, body: Body, config: TrialConfig | None = None, threads: int = 1,
                 world: WorldConfig | None = None) -> None:
        self.body = body
        self.config = config or TrialConfig()
        self.world = world or WorldConfig()
        self.task = resolve_task(self.world.task)
        self.ground = ground_of(self.world)
        self.sim: SimModel = build_model(body, self.config.physics, self.world)
        self.network = CPGNetwork.from_body(body)
        self.cpg = self.config.cpg(self.network)
        self.threads = max(1, int(threads))
        self._datas = [mujoco.MjData(self.sim.model) for _ in range(self.threads)]
        data = self._datas[0]
        mujoco.mj_resetData(self.sim.model, data)
        mujoco.mj_forward(self.sim.model, data)
        self._initial = np.empty(mujoco.mj_stateSize(self.sim.model, _STATE))
        mujoco.mj_getState(self.sim.model, data, self._initial, _STATE)
        self.last_physics_seconds = 0.0  # wall time of the C rollout in the last evaluate

    @property
    def n_params(self) -> int:
        return self.network.n_params

    def controls(self, params: np.ndarray) -> np.ndarray:
        """Servo targets per controller step for a batch: (batch, n_controls, n_joints)."""
        out = self.cpg.outputs(params, self.config.n_controls)
        return out * self.body.hardware.joint_range

    def evaluate(self, params: np.ndarray | Sequence[Sequence[float]]) -> list[TrialResult]:
        """Run one open-loop trial per row of ``params`` (unit cube) and score each."""
        start = time.perf_counter()
        p = check_params(params, self.n_params)
        cfg = self.config
        targets = self.controls(p)
        per_step = np.repeat(targets, cfg.steps_per_control, axis=1)
        t = time.perf_counter()
        states, _ = rollout.rollout(self.sim.model, self._datas, self._initial, per_step,
                                    persistent_pool=self.threads > 1)
        self.last_physics_seconds = time.perf_counter() - t
        wall = (time.perf_counter() - start) / len(p)
        return [self._result(self._initial, states[b], wall) for b in range(len(p))]

    def _result(self, initial: np.ndarray, states: np.ndarray, wall: float) -> TrialResult:
        cfg = self.config
        spc = cfg.steps_per_control
        h = self.sim.robot
        # state columns: time, then qpos; sample at every controller step, t = 0 included
        samples = np.vstack([initial[None, :], states[spc - 1::spc]])
        qpos = samples[:, 1 + h.qpos: 1 + h.qpos + 7]
        times = samples[:, 0]
        return finish(times, qpos, self.task, self.world, self.ground, wall)


def finish(times: np.ndarray, qpos: np.ndarray, task: Task, world: WorldConfig,
           ground: Ground, wall: float, failure: str | None = None) -> TrialResult:
    """Turn sampled free-joint states into a trial scored by ``task`` (or failed)."""
    xy, z = qpos[:, :2].copy(), qpos[:, 2].copy()
    heading = heading_from_quat(qpos[:, 3:7])
    failure = failure or divergence(times, xy, z, _ground_under(ground, xy, z))
    sim = round(float(times[-1] - times[0]), 9)  # MuJoCo sums its timesteps in floating point
    score, broken = None, False
    if not failure:
        trajectory = np.column_stack([xy, z]) - np.array([*xy[0], z[0]])
        try:
            score = task(trajectory, world.target_angle)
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
