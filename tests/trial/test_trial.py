"""Trials: determinism, batching, closed loop, divergence and walking ability."""

from __future__ import annotations

import math

import numpy as np
import pytest

from tests.conftest import SEEDS
from tol.body import Hardware, build_body
from tol.brain.cpg import CPG, CPGNetwork
from tol.core.errors import InputError
from tol.sim.model import build_model
from tol.sim.physics import Physics
from tol.sim.world import ground_of
from tol.trial.closed_loop import Agent, SteeringMemory, bearing, run_closed_loop
from tol.trial.config import TrialConfig, WorldConfig
from tol.trial.evaluate import Evaluator, ParameterError, finish
from tol.trial.result import FAILED_FITNESS, divergence
from tol.trial.run import run_trial
from tol.trial.task import resolve_task

SHORT = TrialConfig(duration=4.0)


@pytest.fixture(scope="module")
def gecko(seed_bodies):
    return Evaluator(seed_bodies["gecko7"], SHORT)


def test_trial_returns_trajectory_heading_and_fitness(gecko):
    (r,) = gecko.evaluate(np.full(gecko.n_params, 0.7))
    assert r.times[0] == 0 and r.times[-1] == pytest.approx(4.0)
    assert len(r.times) == 4 * 20 + 1  # the controller rate, 20 Hz
    assert r.xy.shape == (81, 2) and r.heading.shape == (81,)
    assert r.heading[0] == pytest.approx(math.pi / 2)  # starts facing North
    assert r.score is not None and r.sim_seconds == pytest.approx(4.0)
    assert r.value == r.score["fitness"]


def test_same_inputs_same_fitness_bit_for_bit(gecko):
    p = np.random.default_rng(3).random((3, gecko.n_params))
    a = [r.value for r in gecko.evaluate(p)]
    b = [r.value for r in gecko.evaluate(p)]
    c = [gecko.evaluate(row)[0].value for row in p]  # alone or in a batch
    assert a == b == c


def test_batches_across_threads_are_identical(seed_bodies):
    p = np.random.default_rng(4).random((4, 13))
    one = [r.value for r in Evaluator(seed_bodies["gecko7"], SHORT, threads=1).evaluate(p)]
    two = [r.value for r in Evaluator(seed_bodies["gecko7"], SHORT, threads=2).evaluate(p)]
    assert one == two


def test_closed_loop_at_alpha_zero_equals_open_loop(seed_bodies):
    body = seed_bodies["babyA"]
    ev = Evaluator(body, SHORT)
    p = np.random.default_rng(5).random(ev.n_params)
    (open_loop,) = ev.evaluate(p)
    sim = build_model(body, SHORT.physics)
    net = CPGNetwork.from_body(body)
    outputs = CPG.from_trial(net, SHORT).outputs(p, SHORT.n_controls)[0]
    blind = Agent(sim.robot, outputs, net.sides, body.hardware.joint_range,
                  sensor=lambda m, d, r: 0.0)
    rec = run_closed_loop(sim, [blind], SHORT.steps_per_control, SHORT.control_hz)
    np.testing.assert_array_equal(rec.qpos[0][:, :2], open_loop.xy)


def test_oracle_steering_sees_the_target_side(seed_bodies):
    body = seed_bodies["spider9"]
    cfg = TrialConfig(duration=0.5)
    sim = build_model(body, cfg.physics)
    import mujoco

    data = mujoco.MjData(sim.model)
    mujoco.mj_forward(sim.model, data)
    assert bearing(data, sim.robot, np.array([-1.0, 1.0])) == pytest.approx(-45.0)
    assert bearing(data, sim.robot, np.array([1.0, 1.0])) == pytest.approx(45.0)
    assert bearing(data, sim.robot, np.array([0.0, 2.0])) == pytest.approx(0.0)
    r = run_trial(body, np.full(18, 0.5), cfg, target_xy=(0.3, 1.0))
    assert r.score is not None


def test_steering_memory():
    m = SteeringMemory(beta_deg=30.0, search=-1)
    assert m.update(None) == -15.0  # before the first sighting: turn left
    assert m.update(10.0) == 10.0
    assert m.update(None) == 10.0  # lost: keep the last angle
    assert m.update(50.0) == 30.0  # clipped to the field of view


def test_diverging_simulation_is_a_failed_trial(seed_bodies):
    wild = Hardware(servo_kp=1e4, servo_effort=1e3, joint_armature=0.0)
    body = build_body(seed_bodies["gecko7"].genome, wild)
    ev = Evaluator(body, TrialConfig(duration=2.0, physics=Physics(timestep=0.01)))
    (r,) = ev.evaluate(np.random.default_rng(0).random(ev.n_params))
    assert r.failed and r.score is None
    assert "diverged" in r.failure or "thrown" in r.failure
    assert r.value == FAILED_FITNESS


def test_divergence_reasons():
    t = np.arange(5) * 0.05
    xy = np.zeros((5, 2))
    z = np.full(5, 0.02)
    assert divergence(t, xy, z) is None
    bad = xy.copy()
    bad[3, 0] = np.nan
    assert "NaN at t = 0.15" in divergence(t, bad, z)
    high = z.copy()
    high[2] = 3.0
    assert "thrown off the ground" in divergence(t, xy, high)
    jump = xy.copy()
    jump[4] = [2.0, 0.0]
    assert "diverged" in divergence(t, jump, z)
    world = WorldConfig()
    failed = finish(t, np.column_stack([bad, z, np.ones(5), np.zeros((5, 3))]),
                    resolve_task(world.task), world, ground_of(world), 0.0)
    assert failed.failed and failed.value == FAILED_FITNESS


@pytest.mark.parametrize("params", [np.zeros(5), np.full(13, 1.5), np.full(13, np.nan),
                                    np.full((2, 3, 13), 0.5)])
def test_bad_parameters_are_refused(gecko, params):
    with pytest.raises(ParameterError):
        gecko.evaluate(params)


def test_config_refuses_bad_durations_and_step_ratios():
    with pytest.raises(InputError, match="duration: must be positive"):
        TrialConfig(duration=-1)
    with pytest.raises(InputError, match=r"control_hz: .* whole number"):
        TrialConfig(physics=Physics(timestep=0.003))
    with pytest.raises(InputError, match=r"duration: .* shorter than one controller step"):
        TrialConfig(duration=0.01)


@pytest.mark.parametrize("name", SEEDS)
@pytest.mark.slow
def test_best_of_50_random_controllers_walks_forward(name, seed_bodies):
    """Actuation and friction allow walking: the best random gait gains 0.3 m in 60 s. The
    50 are tried ten at a time, in their order, until one does (a trial's result does not
    depend on its batch: tested above)."""
    ev = Evaluator(seed_bodies[name], TrialConfig(), threads=2)
    p = np.random.default_rng(2024).random((50, ev.n_params))
    forward = []
    for rows in np.split(p, 5):
        forward += [r.xy[-1, 1] - r.xy[0, 1] for r in ev.evaluate(rows) if not r.failed]
        if max(forward, default=-np.inf) >= 0.3:
            break
    assert max(forward) >= 0.3
