"""MuJoCo models built from bodies: units, servos, contacts, camera and rest stability."""

from __future__ import annotations

import math
import re

import mujoco
import numpy as np
import pytest

from tests.conftest import SEEDS
from tol.body import BodyError, build_body
from tol.genome import add_module, new_genome
from tol.sim.model import CAMERA, build_model, export_mjcf, model_difference


@pytest.fixture(scope="module")
def models(seed_bodies):
    return {name: build_model(body) for name, body in seed_bodies.items()}


def test_joint_range_compiles_to_radians(models):
    m = models["spider9"].model
    hinge = [j for j in range(m.njnt) if m.jnt_type[j] == mujoco.mjtJoint.mjJNT_HINGE]
    assert len(hinge) == 8
    np.testing.assert_allclose(m.jnt_range[hinge], [[-math.pi / 4, math.pi / 4]] * 8)


def test_each_hinge_has_an_effort_limited_position_servo(models, seed_bodies):
    m = models["gecko7"].model
    hw = seed_bodies["gecko7"].hardware
    assert m.nu == 6
    np.testing.assert_allclose(m.actuator_forcerange, [[-hw.servo_effort, hw.servo_effort]] * 6)
    assert (m.actuator_forcelimited == 1).all()
    assert (m.actuator_biastype == mujoco.mjtBias.mjBIAS_AFFINE).all()
    np.testing.assert_allclose(m.actuator_gainprm[:, 0], hw.servo_kp)


def test_rigid_modules_are_fused_into_one_body(models):
    # world + core link + one link per hinge
    assert models["spider9"].model.nbody == 1 + 1 + 8


def test_masses_follow_the_hardware(models, seed_bodies):
    for name in SEEDS:
        hw = seed_bodies[name].hardware
        b = seed_bodies[name]
        expect = hw.core_mass + b.n_bricks * hw.brick_mass + b.n_hinges * (
            hw.frame_mass + hw.servo_mass)
        assert models[name].model.body_subtreemass[1] == pytest.approx(expect)


def test_attached_modules_never_collide_but_limbs_touch_ground(models):
    sim = models["spider9"]
    m = sim.model
    d = mujoco.MjData(m)
    # bend every hinge fully one way, then the other, so limbs press on the floor
    floor = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_GEOM, "floor")
    touched_floor = set()
    for k in range(400):
        d.ctrl[:] = m.actuator_ctrlrange[:, 0 if k < 200 else 1]
        mujoco.mj_step(m, d, nstep=5)
        for c in d.contact[: d.ncon]:
            b1, b2 = m.geom_bodyid[c.geom1], m.geom_bodyid[c.geom2]
            if floor in (c.geom1, c.geom2):
                touched_floor.add(b2 if c.geom1 == floor else b1)
            else:
                assert m.body_parentid[b1] != b2 and m.body_parentid[b2] != b1
    assert len(touched_floor - {sim.robot.root}) > 0


def test_camera_looks_north_from_the_core(models):
    sim = models["babyA"]
    m = sim.model
    d = mujoco.MjData(m)
    mujoco.mj_forward(m, d)
    cam = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_CAMERA, CAMERA)
    assert cam == sim.robot.camera
    view = -d.cam_xmat[cam].reshape(3, 3)[:, 2]  # cameras look along their -z
    np.testing.assert_allclose(view, [0, 1, 0], atol=1e-12)
    assert m.cam_bodyid[cam] == sim.robot.root
    hfov = 2 * math.degrees(math.atan(math.tan(math.radians(m.cam_fovy[cam] / 2)) * 4 / 3))
    assert hfov == pytest.approx(62.2)


@pytest.mark.parametrize("name", SEEDS)
def test_seed_robots_rest_stably_for_ten_seconds(name, models):
    m = models[name].model
    d = mujoco.MjData(m)
    mujoco.mj_forward(m, d)
    start = d.qpos[:3].copy()
    heights, drift = [], []
    for _ in range(100):  # 10 s in steps of 0.1 s, servos holding 0
        mujoco.mj_step(m, d, nstep=round(0.1 / m.opt.timestep))
        assert np.isfinite(d.qpos).all()
        heights.append(d.qpos[2])
        drift.append(np.linalg.norm(d.qpos[:2] - start[:2]))
    assert max(drift) < 0.005  # m: no sliding
    settled = np.array(heights[10:])
    assert settled.max() - settled.min() < 0.001  # no bouncing after the first second
    assert abs(heights[-1] - start[2]) < 0.005  # it rests where it was put
    assert np.abs(d.qvel).max() < 0.01  # and comes to rest


def test_parts_that_overlap_in_space_are_refused():
    # Grid-valid, but the third brick sits inside the (larger) core.
    g = new_genome()
    add_module(g, "core", 1, "a", "brick")
    add_module(g, "a", 2, "b", "brick")
    add_module(g, "b", 2, "c", "brick")
    with pytest.raises(BodyError, match="overlap in space"):
        build_body(g)


def test_a_reversed_hinge_builds_with_its_joint_near_the_parent():
    g = new_genome()
    add_module(g, "core", 1, "h", "hinge")
    add_module(g, "h", 1, "b", "brick")
    normal = build_body(g).joints[0].position[1]
    g.nodes["h"]["reversed"] = True
    reversed_ = build_body(g).joints[0].position[1]
    assert reversed_ < normal
    build_model(build_body(g))


@pytest.mark.parametrize("terrain", ["flat", "hills"])
def test_an_exported_model_compiles_back_to_the_one_simulated(tmp_path, seed_bodies, terrain):
    """The MJCF file tol writes loads on its own into the model tol simulates; a file
    changed by one geom's size is told apart."""
    from tol.trial.config import WorldConfig

    body, world = seed_bodies["gecko7"], WorldConfig(terrain=terrain)
    path = export_mjcf(body, world, tmp_path / "m.xml")
    built = build_model(body, world=world).model
    assert model_difference(built, mujoco.MjModel.from_xml_path(str(path))) is None
    text = path.read_text()
    geom = re.search(r'<geom [^>]*size="([\d.e-]+)', text)  # the first geom's first size
    changed = text[:geom.start(1)] + f"{float(geom.group(1)) * 1.5:g}" + text[geom.end(1):]
    assert model_difference(built, mujoco.MjModel.from_xml_string(changed)) == "geom_size"
