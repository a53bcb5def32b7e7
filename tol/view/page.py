"""A self-contained 3-D replay page: one HTML file that plays a recorded trial offline.

The page holds the recording (poses as base64 float32 positions and int16 quaternions,
the geometry, the running fitness, the trial's settings) and three.js, shipped with tol
(``tol/view/three.min.js``, release r111, MIT licence in ``THREE-LICENSE`` beside it), so
it needs no network. It plays in real time, pauses, scrubs, changes speed, orbits, zooms
and follows the robot, draws the core's path and the target direction, and shows the
replayed and the stored fitness. Opened with ``#check`` it checks itself (the canvas is
drawn, two moments differ, one mesh per geom, no error) and says so in ``#replay-check``,
which the tests read in headless Chromium.
"""

from __future__ import annotations

import base64
import html
import json
import math
from dataclasses import replace
from pathlib import Path
from typing import Any

import numpy as np

from tol.core.errors import InputError
from tol.core.settings import to_toml
from tol.core.writing import write_atomic
from tol.learn.config import RunConfig
from tol.view.record import Recording

HERE = Path(__file__).resolve().parent
MAX_PAGE_BYTES = 16 * 2**20  # browsers load it; a page larger than this is refused
QUAT_SCALE = 32767  # quaternion components as int16


def _b64(a: np.ndarray) -> str:
    return base64.b64encode(np.ascontiguousarray(a).tobytes()).decode("ascii")


def _encoded(value: Any) -> Any:
    """Arrays as {"dtype", "b64"} (little-endian, as browsers read typed arrays)."""
    if isinstance(value, np.ndarray):
        little = value.astype(value.dtype.newbyteorder("<"))
        return {"dtype": value.dtype.name, "b64": _b64(little)}
    return value


def trial_settings(run: RunConfig) -> str:
    """A trial's settings as the page lists them: its ``[learning.trial]`` and ``[world]``
    tables."""
    return ("[learning.trial]\n" + to_toml(run.learning.trial).strip() + "\n\n[world]\n"
            + to_toml(run.world).strip())


def payload(rec: Recording, settings: str, stored: float | None,
            command: str | None) -> dict[str, Any]:
    """What the page is given, as JSON."""
    return {
        "robot": rec.title, "fps": rec.fps, "frames": rec.frames, "stride": rec.stride,
        "timestep": rec.timestep, "bodies": rec.positions.shape[1], "core": rec.core,
        "positions": _b64(rec.positions.astype("<f4")),
        "quats": _b64(np.round(rec.quats * QUAT_SCALE).astype("<i2")),
        "quat_scale": QUAT_SCALE,
        "geoms": [{"type": g.type, "size": g.size, "rgba": g.rgba, "body": g.body,
                   "pos": g.pos, "quat": g.quat,
                   **{k: _encoded(v) for k, v in g.extra.items()}} for g in rec.geoms],
        "running": rec.running, "task": rec.task, "target_angle": rec.target_angle,
        "replayed": rec.fitness, "failure": rec.failure, "stored": stored,
        "command": command, "duration": rec.duration, "settings": settings,
    }


def page_text(rec: Recording, settings: str, stored: float | None = None,
              command: str | None = None) -> str:
    """The replay page of a recording, as one HTML document."""
    data = json.dumps(payload(rec, settings, stored, command), separators=(",", ":"),
                      allow_nan=False).replace("</", "<\\/")
    template = (HERE / "replay.html").read_text(encoding="utf-8")
    three = (HERE / "three.min.js").read_text(encoding="utf-8").replace("</script", "<\\/script")
    return (template.replace("@@TITLE@@", html.escape(f"{rec.title}: 3-D replay"))
            .replace("@@THREE@@", three).replace("@@DATA@@", data))


def write_page(path: str | Path, rec: Recording, settings: str, stored: float | None = None,
               command: str | None = None) -> Path:
    """Write the replay page to ``path`` (atomically); ``settings`` is the text the page
    lists as the run's settings. One line, nothing written, if it would be larger than
    :data:`MAX_PAGE_BYTES`, with the frame rate that would fit."""
    text = page_text(rec, settings, stored, command)
    size = len(text.encode("utf-8"))
    if size > MAX_PAGE_BYTES:
        fixed = len(page_text(_one_frame(rec), settings, stored, command).encode("utf-8"))
        fits = rec.fps * (MAX_PAGE_BYTES - fixed) / max(size - fixed, 1)
        raise InputError(f"the replay page would be {size / 2**20:.1f} MB, more than the "
                         f"{MAX_PAGE_BYTES / 2**20:.0f} MB a page may have: record fewer "
                         f"frames (--fps {math.floor(fits * 10) / 10:g} or less)")
    return write_atomic(path, text)


def _one_frame(rec: Recording) -> Recording:
    return replace(rec, positions=rec.positions[:1], quats=rec.quats[:1])
