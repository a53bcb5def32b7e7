"""Robot vision: the angle formula, the ROI search, the shipped detector, training, the
camera sensor in a closed loop, and ``tol vision``. Real renders, real SVMs."""

from __future__ import annotations

import math

import mujoco
import numpy as np
import pytest

from tests.cli import assert_refused, tol
from tol.brain.cpg import CPG, CPGNetwork
from tol.brain.steering import BETA_DEG
from tol.core.errors import InputError
from tol.sim.model import add_robot, compile_world, new_world
from tol.sim.world import add_target
from tol.trial.closed_loop import Agent, OracleSensor, SteeringMemory, run_closed_loop
from tol.trial.config import TrialConfig
from tol.vision import CameraSensor, angle_from_column, column_from_angle, load_model
from tol.vision.camera import RobotCamera, subtree_geoms
from tol.vision.dataset import add_distractor, make_world
from tol.vision.detect import detect, find_rois
from tol.vision.train import save_model, train


@pytest.fixture(scope="module")
def shipped():
    return load_model()


@pytest.fixture(scope="module")
def stage(seed_bodies):
    """spider9 at the origin facing +y, a target and distractors to move about."""
    body = seed_bodies["spider9"]
    spec = new_world()
    add_robot(spec, body)
    add_target(spec, xy=(0, -5))
    shapes = [("sphere", (0.1,), (0.85, 0.05, 0.05, 1)),  # red ball
              ("box", (0.15, 0.15, 0.02), (0.8, 0.05, 0.05, 1)),  # flat red box
              ("cylinder", (0.05, 0.1), (1.0, 0.5, 0.0, 1)),  # orange, the target's shape
              ("box", (0.1, 0.1, 0.1), (0.04, 0.26, 0.72, 1))]  # blue cube
    for i, (shape, size, rgba) in enumerate(shapes):
        add_distractor(spec, f"d{i}", shape, size, rgba, xy=(i, -5))
    sim = compile_world(spec, [("", body)])
    data = mujoco.MjData(sim.model)
    mujoco.mj_forward(sim.model, data)
    camera = RobotCamera(sim.model)
    yield sim, data, camera
    camera.close()


def _place(sim, data, name: str, distance: float, bearing_deg: float) -> None:
    """Put a mocap body ``distance`` m from the camera at ``bearing_deg`` (right positive)."""
    cam = data.cam_xpos[sim.robot.camera]
    b = math.radians(bearing_deg)
    body = mujoco.mj_name2id(sim.model, mujoco.mjtObj.mjOBJ_BODY, name)
    data.mocap_pos[sim.model.body_mocapid[body]] = (cam[0] + distance * math.sin(b),
                                                    cam[1] + distance * math.cos(b), 0)


def _park(sim, data) -> None:
    for i, name in enumerate(["target", "d0", "d1", "d2", "d3"]):
        body = mujoco.mj_name2id(sim.model, mujoco.mjtObj.mjOBJ_BODY, name)
        data.mocap_pos[sim.model.body_mocapid[body]] = (i, -5, 0)


def _shoot(sim, data, camera) -> np.ndarray:
    mujoco.mj_forward(sim.model, data)
    return camera.render(data, sim.robot.camera, subtree_geoms(sim.model, sim.robot.root))


def test_angle_formula():
    n = 160
    assert angle_from_column(n / 2, n) == pytest.approx(0.0, abs=1e-12)
    assert angle_from_column(0, n) == pytest.approx(-BETA_DEG)
    assert angle_from_column(n, n) == pytest.approx(BETA_DEG)
    xs = np.linspace(0, n, 101)
    alphas = angle_from_column(xs, n)
    assert np.all(np.diff(alphas) > 0)  # monotone, left of centre negative
    assert np.all(alphas[xs < n / 2] < 0) and np.all(alphas[xs > n / 2] > 0)
    np.testing.assert_allclose(column_from_angle(alphas, n), xs, atol=1e-9)
    # the paper's camera: 3280 columns, and the unit typo fixed (degrees, not tiny values)
    assert angle_from_column(3280, 3280) == pytest.approx(31.1)
    assert angle_from_column(2460, 3280) == pytest.approx(math.degrees(math.atan(
        820 / (1640 / math.tan(math.radians(31.1))))))


def test_render_keeps_horizontal_field_of_view(stage):
    sim, data, _ = stage
    for w, h in [(160, 120), (160, 90), (320, 240)]:  # 4:3, 16:9, and one to downscale
        with RobotCamera(sim.model, w, h) as cam:
            _park(sim, data)
            _place(sim, data, "target", 1.5, 20.0)
            img = _shoot(sim, data, cam)
            (box,) = find_rois(img, "target", load_model().params)
            expected = column_from_angle(20.0, w)
            assert box.x0 < expected < box.x1


def test_roi_search_finds_a_rendered_red_cylinder(stage, shipped):
    sim, data, camera = stage
    _park(sim, data)
    _place(sim, data, "target", 1.0, -12.0)
    img = _shoot(sim, data, camera)
    (box,) = find_rois(img, "target", shipped.params)
    assert box.x0 < column_from_angle(-12.0, 160) < box.x1
    assert box.y0 < 60 < box.y1  # the camera is at 2.3 cm, below the top of the 20-cm target
    assert find_rois(img, "robot", shipped.params) == []


@pytest.mark.parametrize(("distance", "bearing"), [(0.25, 5.0), (0.6, -22.0), (1.5, 12.0),
                                                   (2.5, -3.0), (3.2, 25.0)])
def test_shipped_model_finds_the_target_angle(stage, shipped, distance, bearing):
    sim, data, camera = stage
    _park(sim, data)
    _place(sim, data, "target", distance, bearing)
    # a red ball beside it (not touching it in the image: touching red blobs are one ROI)
    _place(sim, data, "d0", 1.2, bearing - 20 if bearing > 0 else bearing + 20)
    dets = detect(_shoot(sim, data, camera), "target", shipped)
    assert len(dets) == 1
    assert abs(dets[0].alpha - bearing) < 3.0


def test_shipped_model_rejects_distractors(stage, shipped):
    sim, data, camera = stage
    _park(sim, data)
    for name, distance, bearing in [("d0", 1.0, -20), ("d1", 0.8, 0), ("d2", 1.5, 15),
                                    ("d3", 1.2, 25)]:
        _place(sim, data, name, distance, bearing)
    img = _shoot(sim, data, camera)
    assert find_rois(img, "target", shipped.params)  # red things are there to be looked at
    assert detect(img, "target", shipped) == []
    assert detect(img, "robot", shipped) == []


@pytest.mark.slow
def test_training_is_deterministic(tmp_path):
    world = make_world()
    try:
        a = train(seed=3, n_scenes=12, kinds=("target",), world=world)
        b = train(seed=3, n_scenes=12, kinds=("target",), world=world)
        c = train(seed=4, n_scenes=12, kinds=("target",), world=world)
    finally:
        world.close()
    np.testing.assert_array_equal(a.classifiers["target"].weights,
                                  b.classifiers["target"].weights)
    assert a.classifiers["target"].bias == b.classifiers["target"].bias
    assert not np.array_equal(a.classifiers["target"].weights, c.classifiers["target"].weights)
    path = save_model(a, tmp_path / "m.npz")
    back = load_model(path)
    np.testing.assert_array_equal(back.classifiers["target"].weights,
                                  a.classifiers["target"].weights)
    assert back.params == a.params and back.meta["seed"] == 3


def test_load_model_refuses_bad_files(tmp_path):
    with pytest.raises(InputError, match="no such vision model"):
        load_model(tmp_path / "missing.npz")
    junk = tmp_path / "junk.npz"
    junk.write_bytes(b"not a zip file")
    with pytest.raises(InputError, match="not a readable vision model"):
        load_model(junk)


def test_camera_sensor_agrees_with_the_oracle_in_a_closed_loop(seed_bodies, shipped):
    body = seed_bodies["spider9"]
    cfg = TrialConfig(duration=1.0)
    spec = new_world(cfg.physics)
    add_robot(spec, body)
    add_target(spec, xy=(0.5, 1.5))
    sim = compile_world(spec, [("", body)])
    target = mujoco.mj_name2id(sim.model, mujoco.mjtObj.mjOBJ_BODY, "target")
    net = CPGNetwork.from_body(body)
    outputs = CPG.from_trial(net, cfg).outputs(np.random.default_rng(1).random(net.n_params),
                                   cfg.n_controls)[0]
    oracle, camera = OracleSensor(target), CameraSensor("target", shipped)
    pairs = []

    def both(model, data, robot):
        seen = camera(model, data, robot)
        pairs.append((oracle(model, data, robot), seen))
        return seen

    agent = Agent(sim.robot, outputs, net.sides, body.hardware.joint_range, both,
                  SteeringMemory())
    rec = run_closed_loop(sim, [agent], cfg.steps_per_control, cfg.control_hz)
    camera.close()
    assert len(pairs) == 20 and rec.seen[0][1:].all()
    # the oracle measures from the core's centre, the camera sits 4.5 cm ahead of it
    assert max(abs(o - c) for o, c in pairs) < 2.0
    assert pairs[0][1] == pytest.approx(math.degrees(math.atan2(0.5, 1.5 - 0.0455)), abs=0.5)


@pytest.mark.slow
def test_robot_sensor_sees_another_robot_but_not_itself(seed_bodies, shipped):
    baby, spider = seed_bodies["babyA"], seed_bodies["spider9"]
    spec = new_world()
    add_robot(spec, baby)  # its front hinge sits right in front of its camera
    add_target(spec, xy=(0.0, 1.0))
    sim = compile_world(spec, [("", baby)])
    data = mujoco.MjData(sim.model)
    mujoco.mj_forward(sim.model, data)
    with CameraSensor("robot", shipped) as own, CameraSensor("target", shipped) as eye, \
            CameraSensor("target", shipped, exclude=None) as blind:
        assert own(sim.model, data, sim.robot) is None
        assert eye(sim.model, data, sim.robot) == pytest.approx(0.0, abs=0.5)
        assert blind(sim.model, data, sim.robot) is None  # its own hinge hides the target

    spec = new_world()
    add_robot(spec, baby)
    add_robot(spec, spider, prefix="s_", xy=(0.4, 1.5), heading=0.3)
    sim = compile_world(spec, [("", baby), ("s_", spider)])
    data = mujoco.MjData(sim.model)
    mujoco.mj_forward(sim.model, data)
    cam, core = data.cam_xpos[sim.robot.camera], data.xpos[sim.robots[1].root]
    with CameraSensor("robot", shipped) as follower:
        alpha = follower(sim.model, data, sim.robot)
    assert alpha == pytest.approx(math.degrees(math.atan2(core[0] - cam[0], core[1] - cam[1])),
                                  abs=2.0)


def test_cli_eval_json_has_the_numbers():
    run = tol("vision", "eval", "--json", "--n", "8", "--seed", "5")
    assert run.code == 0, run.err
    out = run.json()
    for kind in ("target", "robot"):
        r = out[kind]
        assert {"precision", "recall", "angle_error", "angle_error_within_3m"} <= r.keys()
        assert 0 <= r["precision"] <= 1 and 0 <= r["recall"] <= 1
        assert {"n", "median", "p90"} <= r["angle_error"].keys()


@pytest.mark.slow
def test_cli_refuses_bad_input(tmp_path):
    assert_refused(tol("vision", "eval", "--model", tmp_path / "none.npz"), "no such vision model")
    assert_refused(tol("vision", "eval", "--seed", "-1"), "--seed")
    assert_refused(tol("vision", "train", "--seed", "1"), "-o")  # nowhere to write
    assert_refused(tol("vision", "train", "-o", tmp_path / "m.txt"), ".npz")
    assert not (tmp_path / "m.txt").exists()


def test_cli_train_shows_progress_and_writes_the_model(tmp_path):
    run = tol("vision", "train", "--n", "10", "--kind", "target", "-o", tmp_path / "m.npz")
    assert run.code == 0, run.err
    lines = [x for x in run.err.replace("\r", "\n").splitlines() if x.strip()]
    assert lines[0].startswith("estimate: ")  # tests/system/test_estimates.py reads it
    assert all(x.startswith("rendering scenes ") for x in lines[1:])
    assert lines[-1].startswith("rendering scenes 10/10")  # a line every tenth off a terminal
    assert (tmp_path / "m.npz").is_file() and "wrote" in run.out
