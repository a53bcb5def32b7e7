"""The documentation site builds offline, strictly: a broken link, a missing page or a
results file that is not there fails the build."""

from __future__ import annotations

import shutil
import subprocess
import sys

import pytest

from tests.cli import ROOT


@pytest.mark.slow
def test_the_site_builds_strictly(tmp_path):
    if shutil.which("mkdocs") is None and subprocess.run(
            [sys.executable, "-m", "mkdocs", "--version"], capture_output=True).returncode:
        pytest.fail("mkdocs is not installed: pip install -e '.[docs]'")
    run = subprocess.run([sys.executable, "-m", "mkdocs", "build", "--strict", "--site-dir",
                          str(tmp_path / "site")], cwd=ROOT, capture_output=True, text=True,
                         timeout=600)
    assert run.returncode == 0, run.stderr[-3000:]
    page = (tmp_path / "site" / "reference" / "cli" / "index.html").read_text()
    assert "tol evolve" in page and "--resume" in page  # generated from the parsers
    settings = (tmp_path / "site" / "reference" / "settings" / "index.html").read_text()
    assert "switch_after" in settings
    assert (tmp_path / "site" / "experiments" / "results" / "bea_vs_bo_vs_ea" /
            "spider9.png").is_file()
