"""The documentation site builds offline, strictly: a broken link, a missing page or a
results file that is not there fails the build."""

from __future__ import annotations

import re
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
    measured = (tmp_path / "site" / "results" / "measured" / "index.html").read_text()
    assert "generated:" not in measured and "--8&lt;--" not in measured
    assert "identical" in measured  # the shipped controllers replay to the stored fitness
    triangle = (tmp_path / "site" / "explanation" / "triangle" / "index.html").read_text()
    # the figure and the equations drawn as pictures, no TeX left as text
    assert 'alt="The Triangle of Life' in triangle and triangle.count('class="math"') >= 10
    assert "$$" not in triangle and "\\(" not in triangle


RESULT = re.compile(r"experiments/results/([\w-]+)/")


def test_every_results_folder_a_page_shows_says_what_made_it():
    """A page that shows a results folder's files includes the folder's made.md (the
    command, the commit and the versions), and every included file exists."""
    for page in sorted((ROOT / "docs").rglob("*.md")):
        text = page.read_text()
        for name in sorted(set(RESULT.findall(text)) - {"my_study"}):
            shown = re.search(rf"(--8<-- \"|\.\./|src=\")experiments/results/{name}/", text)
            if not shown:
                continue
            assert (ROOT / "experiments" / "results" / name / "made.md").is_file(), name
            assert f'--8<-- "experiments/results/{name}/made.md"' in text, \
                f"{page.relative_to(ROOT)} shows experiments/results/{name} without its made.md"
        for path, section in re.findall(r'--8<-- "([^":]+)(?::(\w+))?"', text):
            assert (ROOT / path).is_file(), f"{page.relative_to(ROOT)}: {path} is missing"
            if section:  # a section of a file: its markers are there
                assert f"--8<-- [start:{section}]" in (ROOT / path).read_text(), \
                    f"{page.relative_to(ROOT)}: {path} has no section {section}"
