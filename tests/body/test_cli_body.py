"""``tol body``: info, import-revolve, export and picture, and their refusals."""

from __future__ import annotations

import cv2
import mujoco
import numpy as np
import pytest

from tests.cli import assert_refused, tol
from tests.conftest import SEED_YAML


def test_help_everywhere():
    for args in ([], ["body"], ["body", "info"], ["body", "export"], ["body", "picture"],
                 ["body", "import-revolve"]):
        run = tol(*args, "--help")
        assert run.code == 0 and "usage:" in run.out


def test_version_is_the_packages():
    from importlib.metadata import version

    import tol as package

    run = tol("--version")
    assert run.code == 0 and run.out.strip() == f"tol {package.__version__}"
    assert version("tol") == package.__version__


@pytest.mark.parametrize(("name", "weights"), [("spider9", 18), ("gecko7", 13), ("babyA", 16)])
def test_info_json(name, weights):
    run = tol("body", "info", f"genomes/{name}.json", "--json")
    assert run.code == 0, run.err
    info = run.json()
    assert info["cpg_weights"] == weights
    assert {"modules", "hinges", "bricks", "joints"} <= info.keys()
    assert all({"id", "x", "y", "side"} <= j.keys() for j in info["joints"])


def test_info_reads_revolve_yaml_and_seed_names(tmp_path):
    assert tol("body", "info", SEED_YAML / "gecko7.yaml", "--json").json()["modules"] == 13
    assert "babyA: 16 modules" in tol("body", "info", "babyA").out
    assert "babyA: 16 modules" in tol("body", "info", "babyA", cwd=tmp_path).out


def test_unwritable_outputs_are_one_line(tmp_path):
    (tmp_path / "file").write_text("")
    assert_refused(tol("body", "picture", "babyA", "-o", tmp_path / "file" / "x.png"))
    assert_refused(tol("body", "picture", "babyA", "-o", tmp_path / "pic"), "must end in .png")
    assert_refused(tol("body", "export", "babyA", "--mjcf", tmp_path / "file" / "x.xml"))


def test_import_revolve(tmp_path):
    out = tmp_path / "spider.json"
    run = tol("body", "import-revolve", SEED_YAML / "spider9.yaml", "-o", out)
    assert run.code == 0, run.err
    assert tol("body", "info", out, "--json").json()["cpg_weights"] == 18


def test_export_writes_a_model_mujoco_loads_alone(tmp_path):
    out = tmp_path / "gecko.xml"
    assert tol("body", "export", "genomes/gecko7.json", "--mjcf", out).code == 0
    m = mujoco.MjModel.from_xml_path(str(out))
    assert m.nu == 6
    np.testing.assert_allclose(m.jnt_range[1], [-0.7853981634, 0.7853981634], rtol=1e-5)


def test_picture_renders_the_robot(tmp_path):
    out = tmp_path / "baby.png"
    run = tol("body", "picture", "genomes/babyA.json", "-o", out, "--width", "320",
              "--height", "240")
    assert run.code == 0, run.err
    img = cv2.imread(str(out))
    assert img.shape == (240, 320, 3)
    # the robot's blue modules are in the picture
    blue = (img[:, :, 0] > 150) & (img[:, :, 2] < 80)
    assert blue.sum() > 200


@pytest.mark.slow
def test_bad_inputs_are_one_line_exit_2_and_leave_nothing(tmp_path):
    out = tmp_path / "out.json"
    assert_refused(tol("body", "info", tmp_path / "missing.json"), "no such")
    (tmp_path / "bad.json").write_text("{not json")
    assert_refused(tol("body", "info", tmp_path / "bad.json"), "not valid JSON")
    (tmp_path / "deep.json").write_text('{"modules": ' + "[" * 100_000 + "]" * 100_000 + "}")
    assert_refused(tol("body", "info", tmp_path / "deep.json"), "nested too deeply")
    deep = "body: " + "".join(f"{{id: M{i}, type: {'CoreComponent' if i == 0 else 'FixedBrick'}"
                              ", children: {1: " for i in range(10_000)) + "{}" \
        + "}}" * 10_000 + "\n"
    (tmp_path / "deep.yaml").write_text(deep)
    assert_refused(tol("body", "import-revolve", tmp_path / "deep.yaml", "-o", out))
    assert not out.exists()
    (tmp_path / "bad.yaml").write_text("body: [1, 2")
    assert_refused(tol("body", "import-revolve", tmp_path / "bad.yaml", "-o", out), "YAML")
    (tmp_path / "wheel.yaml").write_text("body:\n  id: C\n  type: Core\n  children:\n"
                                         "    1:\n      id: W\n      type: Wheel\n")
    assert_refused(tol("body", "import-revolve", tmp_path / "wheel.yaml", "-o", out),
                   "'W'", "Wheel")
    (tmp_path / "cycle.json").write_text(
        '{"format": "tol-genome", "version": 1, "modules": [{"id": "c", "type": "core"},'
        '{"id": "a", "type": "brick"}, {"id": "b", "type": "brick"}], "connections": ['
        '{"parent": "a", "child": "b", "slot": 1}, {"parent": "b", "child": "a", "slot": 1}]}')
    for cmd in (["body", "info", tmp_path / "cycle.json"],
                ["body", "export", tmp_path / "cycle.json", "--mjcf", tmp_path / "o.xml"],
                ["body", "picture", tmp_path / "cycle.json", "-o", tmp_path / "o.png"]):
        assert_refused(tol(*cmd), "cycle")
    assert_refused(tol("body", "frobnicate"), "invalid choice")
    assert list(tmp_path.glob("o*")) == [] and not out.exists()
