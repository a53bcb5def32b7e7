"""What a plain `pip install .` gets: the wheel holds the shipped data and the licence."""

from __future__ import annotations

import subprocess
import sys
import tomllib
import zipfile

import pytest

from tests.cli import ROOT
from tol.core.shipped import DATA


@pytest.mark.slow
def test_the_wheel_ships_every_data_file_and_the_licence(tmp_path):
    subprocess.run([sys.executable, "-m", "pip", "wheel", "--no-deps",
                    "-q", "-w", tmp_path, ROOT], check=True, capture_output=True, cwd=tmp_path)
    (wheel,) = tmp_path.glob("tol-*.whl")
    names = set(zipfile.ZipFile(wheel).namelist())
    patterns = tomllib.loads((ROOT / "pyproject.toml").read_text())["tool"]["setuptools"][
        "package-data"]["tol"]
    package = DATA.parent  # the data links (genomes/, experiments/) followed, as pip does
    shipped = {f"tol/{p.relative_to(package).as_posix()}" for pattern in patterns
               for p in package.glob(pattern) if p.is_file()}
    assert {"tol/data/genomes/spider9.json", "tol/data/experiments/quick.toml",
            "tol/data/experiments/study/terrain_hills.toml", "tol/data/learned/gecko7.json",
            "tol/data/vision_model.npz", "tol/lab/analysis/report.html",
            "tol/view/replay.html", "tol/view/three.min.js", "tol/view/THREE-LICENSE"} <= shipped
    assert shipped <= names, shipped - names
    assert any(n.endswith(".dist-info/licenses/LICENSE") or n.endswith("/LICENSE")
               for n in names)


def test_the_citation_gives_the_package_version():
    import re

    import tol

    cff = (ROOT / "CITATION.cff").read_text()
    assert re.search(r"^version: (\S+)$", cff, re.M).group(1) == tol.__version__
