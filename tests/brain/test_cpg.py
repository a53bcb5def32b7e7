"""The CPG network: derived from the body, exact and literal dynamics, steering."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest
from scipy.linalg import expm

from tol.body import build_body, frame_of_reference
from tol.body.random import random_genome
from tol.brain.cpg import CPG, INITIAL_STATE, CPGNetwork, weights_from_unit
from tol.brain.steering import BETA_DEG, steering_gain, steering_scale
from tol.core.errors import InputError
from tol.genome.io import load_genome
from tol.trial.config import TrialConfig


def single_oscillator(weight: float, **kw) -> tuple[CPG, np.ndarray]:
    net = CPGNetwork(("h",), np.array([0]), np.zeros((0, 2), dtype=int))
    u = np.array([(weight + 1) / 2])  # the unit-cube sample for the weight
    return CPG.from_trial(net, replace(TrialConfig(), **kw)), u


def test_parameter_count_matches_body_info(seed_bodies):
    for body in seed_bodies.values():
        assert CPGNetwork.from_body(body).n_params == frame_of_reference(body)["cpg_weights"]


def test_parameter_count_for_random_bodies():
    for seed in range(15):
        body = build_body(random_genome(np.random.default_rng(seed), (4, 20)))
        net = CPGNetwork.from_body(body)
        assert net.n_params == frame_of_reference(body)["cpg_weights"]


def test_system_matrix_is_the_papers_and_skew_symmetric(seed_bodies):
    net = CPGNetwork.from_body(seed_bodies["gecko7"])
    w = np.random.default_rng(0).uniform(-1, 1, net.n_params)
    a = net.system_matrix(w)
    n = net.n_oscillators
    np.testing.assert_array_equal(a, -a.T)
    for i in range(n):
        assert a[n + i, i] == w[i]  # dy_i/dt = w_xy x_i
        assert a[i, n + i] == -w[i]  # dx_i/dt = w_yx y_i, w_yx = -w_xy
    for k, (i, j) in enumerate(net.pairs):
        assert a[i, j] == w[n + k] and a[j, i] == -w[n + k]
    assert np.count_nonzero(a[n:, n:]) == 0  # no y-to-y couplings


def test_exact_update_is_the_matrix_exponential(seed_bodies):
    net = CPGNetwork.from_body(seed_bodies["spider9"])
    cpg = CPG.from_trial(net, TrialConfig(control_hz=20.0, hz_per_weight=1.0))
    u = np.random.default_rng(1).random(net.n_params)
    out = cpg.outputs(u, 300)[0]
    a = net.system_matrix(weights_from_unit(u, (-1.0, 1.0)))
    n = net.n_oscillators
    z0 = np.r_[np.full(n, INITIAL_STATE[0]), np.full(n, INITIAL_STATE[1])]
    for k in (0, 1, 17, 299):
        z = expm(a * 2 * np.pi * k / 20.0) @ z0
        np.testing.assert_allclose(out[k], np.tanh(z[:n]), atol=1e-9)


def test_exact_update_conserves_amplitude(seed_bodies):
    net = CPGNetwork.from_body(seed_bodies["babyA"])
    cpg = CPG.from_trial(net, TrialConfig())
    u = np.random.default_rng(2).random(net.n_params)
    out = cpg.outputs(u, 20 * 600)[0]  # ten minutes
    assert np.isfinite(out).all()
    x = np.arctanh(np.clip(out, -1 + 1e-15, 1 - 1e-15))
    assert np.abs(x).max() <= np.sqrt(net.n_oscillators) + 1e-6  # |z| = sqrt(n) forever


def test_time_scale_gives_the_documented_frequency():
    cpg, u = single_oscillator(0.5, control_hz=100.0, hz_per_weight=1.0)
    out = cpg.outputs(u, 100 * 20)[0, :, 0]  # 20 s
    crossings = np.count_nonzero(np.diff(np.sign(out)) != 0)
    assert crossings / 2 / 20 == pytest.approx(0.5, abs=0.03)  # 0.5 Hz at weight 0.5


def test_literal_update_grows_by_twelve_percent_per_step():
    cpg, u = single_oscillator(0.5, cpg_update="literal")
    x = np.arctanh(np.clip(cpg.outputs(u, 3)[0, :, 0], -1 + 1e-15, 1 - 1e-15))
    # one step of (I + A) from (x0, y0) = (-0.707, 0.707): x1 = x0 + 0.5 * y0 ... per paper
    assert x[0] == pytest.approx(INITIAL_STATE[0])
    assert x[1] == pytest.approx(INITIAL_STATE[0] - 0.5 * INITIAL_STATE[1])
    net = cpg.network
    a = np.eye(2) + net.system_matrix(np.array([0.5]))
    assert np.linalg.norm(a @ [1.0, 0.0]) == pytest.approx(np.sqrt(1.25))  # ~1.118


def test_literal_update_saturates_without_overflow():
    cpg, u = single_oscillator(0.7, cpg_update="literal")
    out = cpg.outputs(u, 20 * 600)[0, :, 0]
    assert np.isfinite(out).all()
    assert np.mean(np.abs(out[-200:]) > 0.999) > 0.9  # a square wave


def test_unknown_update_is_refused():
    with pytest.raises(InputError, match="cpg_update: must be one of 'exact', 'literal'"):
        single_oscillator(0.5, cpg_update="euler")
    with pytest.raises(ValueError, match="unknown CPG update"):
        CPG(CPGNetwork.from_body(build_body(load_genome("gecko7"))), 20.0, 1.0,
            "euler", (-1.0, 1.0))


def test_weights_map_the_unit_cube_onto_the_range():
    np.testing.assert_allclose(weights_from_unit([0, 0.5, 1], (-1.0, 1.0)), [-1, 0, 1])
    np.testing.assert_allclose(weights_from_unit([0, 1], (-1.5, 1.5)), [-1.5, 1.5])


def test_steering_gain():
    assert steering_gain(0.0) == 1.0
    assert steering_gain(BETA_DEG) == 0.0
    assert steering_gain(-BETA_DEG / 2) == pytest.approx(0.5**7)
    assert steering_gain(90.0) == 0.0  # clipped to the field of view


def test_steering_scales_the_side_of_the_target():
    sides = np.array([-1, -1, 0, 1])
    d = steering_gain(10.0)
    np.testing.assert_allclose(steering_scale(-10.0, sides), [d, d, 1, 1])  # target left
    np.testing.assert_allclose(steering_scale(10.0, sides), [1, 1, 1, d])  # target right
    np.testing.assert_array_equal(steering_scale(0.0, sides), [1, 1, 1, 1])
    batch = steering_scale(np.array([-10.0, 10.0]), sides)
    assert batch.shape == (2, 4)
