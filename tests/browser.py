"""Pages in a real browser: headless Chromium (WebGL in software) and what a 3-D replay
page says of itself once drawn."""

from __future__ import annotations

import json
import re
import shutil
import subprocess
from pathlib import Path

CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser")


def payload(page: Path) -> dict:
    """The recording a replay page holds, as the page's script reads it."""
    found = re.search(r'<script id="replay-data" type="application/json">(.*?)</script>',
                      page.read_text(), re.S)
    assert found
    return json.loads(found.group(1).replace("<\\/", "</"))


def page_check(page: Path, tmp_path: Path) -> dict:
    """What a replay page says of itself once Chromium has drawn it (``#check``): the
    canvas's spread of brightness, the share of pixels two moments differ in, its meshes
    and the errors it saw."""
    dom = subprocess.run([CHROMIUM, "--headless=new", "--no-sandbox", "--disable-gpu",
                          "--window-size=800,600", "--virtual-time-budget=15000",
                          f"--user-data-dir={tmp_path / 'profile'}", "--dump-dom",
                          page.as_uri() + "#check"],
                         capture_output=True, text=True, timeout=120).stdout
    found = re.search(r'<pre id="replay-check">([^<]+)</pre>', dom)
    assert found, dom[-2000:]
    return json.loads(found.group(1))
