"""The frame of reference and the CPG counts of the paper's robots (one weight per oscillator
plus one per coupled pair, as Revolve's code counts them), for seeds and other bodies."""

from __future__ import annotations

import pytest

from tol.body import build_body, couplings, frame_of_reference
from tol.genome import add_module, new_genome

TABLE = {  # modules, hinges, bricks, coupled pairs, weights, (left, right, middle)
    "spider9": (17, 8, 8, 10, 18, (2, 2, 4)),
    "gecko7": (13, 6, 6, 7, 13, (2, 2, 2)),
    "babyA": (16, 8, 7, 8, 16, (2, 4, 2)),
}


@pytest.mark.parametrize("name", TABLE)
def test_counts_match_reference(name, seed_bodies):
    info = frame_of_reference(seed_bodies[name])
    modules, hinges, bricks, pairs, weights, sides = TABLE[name]
    assert (info["modules"], info["hinges"], info["bricks"]) == (modules, hinges, bricks)
    assert info["coupled_pairs"] == pairs
    assert info["cpg_weights"] == weights
    assert (info["sides"]["left"], info["sides"]["right"], info["sides"]["middle"]) == sides


def test_spider_hinge_coordinates(seed_bodies):
    grid = {(j.x, j.y) for j in seed_bodies["spider9"].joints}
    assert grid == {(1, 0), (-1, 0), (3, 0), (-3, 0), (0, 1), (0, -1), (0, 3), (0, -3)}


def test_sides_follow_x(seed_bodies):
    for body in seed_bodies.values():
        for j in body.joints:
            assert j.side == ("left" if j.x < 0 else "right" if j.x > 0 else "middle")


def test_north_is_the_camera_not_a_fixed_slot():
    # The same body with the camera on the core's right face: the leg on the front
    # slot is now on the robot's left.
    g = new_genome(camera_slot=3)
    add_module(g, "core", 1, "h", "hinge")
    add_module(g, "h", 1, "b", "brick")
    body = build_body(g)
    (joint,) = body.joints
    assert (joint.x, joint.y, joint.side) == (-1, 0, "left")
    assert body.cells["b"].pos == (-2, 0, 0)


def test_couplings_are_manhattan_distance_two(seed_bodies):
    for body in seed_bodies.values():
        pairs = set(couplings(body))
        for i, a in enumerate(body.joints):
            for j, b in enumerate(body.joints):
                if i < j:
                    dist = sum(abs(p - q) for p, q in zip(a.grid, b.grid, strict=True))
                    assert ((i, j) in pairs) == (dist == 2)


def test_joint_order_is_north_to_south_then_west_to_east(seed_bodies):
    keys = [(-j.y, j.x) for j in seed_bodies["babyA"].joints]
    assert keys == sorted(keys)


def test_hinge_axes_lift_or_swing(seed_bodies):
    body = seed_bodies["gecko7"]
    axes = {j.module: j.axis for j in body.joints}
    # orientation 0 after the core's left slot: horizontal axis across the limb
    assert abs(axes["Leg00Joint"][2]) < 1e-9 and abs(axes["Leg00Joint"][0]) < 1e-9
    # orientation 90: vertical axis, swings sideways
    assert abs(abs(axes["BodyJoint0"][2]) - 1) < 1e-9
