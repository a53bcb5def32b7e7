"""The directed-locomotion fitness on synthetic trajectories, with exact values."""

from __future__ import annotations

import math

import numpy as np
import pytest

from tol.trial.fitness import EPS, W_PENALTY, directed_locomotion, path_length


def line(start, end, n=61):
    return np.linspace(start, end, n)


def test_straight_along_gamma():
    f = directed_locomotion(line((0, 0), (0, 2)))
    assert f.displacement == pytest.approx(2.0)
    assert f.delta == 0.0
    assert f.e1 == pytest.approx(2.0) and f.e2 == pytest.approx(0.0)
    assert f.e3 == pytest.approx(2.0 / (2.0 + EPS))
    assert f.fitness == pytest.approx(2.0 * 2.0 / (2.0 + EPS))


def test_straight_along_another_gamma():
    # 90 degrees clockwise from North is East
    f = directed_locomotion(line((0, 0), (1.5, 0)), target_angle=90)
    assert f.delta == pytest.approx(0.0, abs=1e-12)
    assert f.fitness == pytest.approx(1.5, rel=1e-9)


def test_perpendicular_scores_zero():
    f = directed_locomotion(line((0, 0), (1, 0)))
    assert f.delta == pytest.approx(math.pi / 2)
    assert f.e1 == pytest.approx(0.0, abs=1e-15)
    assert f.e2 == pytest.approx(1.0)
    assert f.fitness == pytest.approx(0.0, abs=1e-15)


def test_backwards_is_negative():
    f = directed_locomotion(line((0, 0), (0, -1)))
    assert f.delta == pytest.approx(math.pi)
    assert f.e1 == pytest.approx(-1.0)
    assert f.fitness == pytest.approx(-1.0 / (math.pi + 1), rel=1e-9)


def test_oblique_end_point():
    f = directed_locomotion(line((0, 0), (1, 1)))
    d, delta = math.sqrt(2), math.pi / 4
    e1, e2 = d * math.cos(delta), d * math.sin(delta)
    e3 = e1 / (d + EPS)
    assert f.fitness == pytest.approx(e3 * (e1 / (delta + 1) - W_PENALTY * e2), rel=1e-12)


def test_curved_path_is_penalised_by_its_length():
    # half circle of radius 1 from (0, 0) to (0, 2), bulging East
    t = np.linspace(-math.pi / 2, math.pi / 2, 2001)
    xy = np.column_stack([np.cos(t), 1 + np.sin(t)])
    f = directed_locomotion(xy)
    assert f.path_length == pytest.approx(math.pi, rel=1e-5)
    assert f.e3 == pytest.approx(2 / math.pi, rel=1e-5)
    assert f.fitness == pytest.approx(2 * 2 / math.pi, rel=1e-5)
    straight = directed_locomotion(line((0, 0), (0, 2)))
    assert f.fitness < straight.fitness


def test_standing_still_scores_zero():
    f = directed_locomotion(np.zeros((100, 2)))
    assert (f.fitness, f.displacement, f.delta, f.path_length) == (0.0, 0.0, 0.0, 0.0)


def test_path_length():
    assert path_length([[0, 0], [3, 4], [3, 0]]) == pytest.approx(9.0)
    assert path_length([[1, 1]]) == 0.0
