"""Offscreen rendering (EGL or OSMesa, no display): pictures of bodies and videos of trials."""

from __future__ import annotations

import contextlib
import os
import sys
import warnings
from collections.abc import Iterator
from pathlib import Path
from typing import TYPE_CHECKING

from tol.core.errors import InputError
from tol.core.writing import VIDEO_CODECS, atomic_path

if TYPE_CHECKING:
    import mujoco
    import numpy as np


def overview_camera(center: np.ndarray | tuple[float, ...], distance: float, azimuth: float = 135.0,
                    elevation: float = -35.0) -> mujoco.MjvCamera:
    """A free camera looking at ``center`` from above and aside."""
    import mujoco

    cam = mujoco.MjvCamera()
    cam.type = mujoco.mjtCamera.mjCAMERA_FREE
    cam.lookat[:] = center
    cam.distance = distance
    cam.azimuth = azimuth
    cam.elevation = elevation
    return cam


def robot_extent(model: mujoco.MjModel, data: mujoco.MjData, root: int) -> tuple[np.ndarray, float]:
    """Centre and radius of the geoms that belong to the subtree of body ``root``."""
    import numpy as np  # here: the sizes above are read by every --help

    ids = [i for i in range(model.ngeom) if _in_subtree(model, model.geom_bodyid[i], root)]
    pts = data.geom_xpos[ids]
    center = pts.mean(axis=0)
    radius = float(np.max(np.linalg.norm(pts - center, axis=1) + model.geom_rbound[ids]))
    return center, radius


def _in_subtree(model: mujoco.MjModel, body: int, root: int) -> bool:
    while body > 0:
        if body == root:
            return True
        body = model.body_parentid[body]
    return False


PICTURE_SIZE = (800, 600)  # pixels, width and height
VIDEO_SIZE = (640, 480)
MIN_SIZE, MAX_SIZE = (16, 16), (1920, 1080)
STRIP_FRAMES, MAX_STRIP = 6, 12  # frames in a gait strip (the gait in one picture)


def check_strip(frames: int) -> None:
    """A gait strip holds at least one frame and at most MAX_STRIP (each of them bounded
    like any picture)."""
    if not 1 <= frames <= MAX_STRIP:
        raise InputError(f"--frames: {frames} is not between 1 and {MAX_STRIP}")


def check_size(width: int, height: int, what: str) -> None:
    """Offscreen buffers are bounded: refuse sizes outside them before any work."""
    if not (MIN_SIZE[0] <= width <= MAX_SIZE[0] and MIN_SIZE[1] <= height <= MAX_SIZE[1]):
        raise InputError(f"{what} size must be between {MIN_SIZE[0]}x{MIN_SIZE[1]} and "
                         f"{MAX_SIZE[0]}x{MAX_SIZE[1]}, got {width}x{height}")


class RenderingUnavailable(InputError):
    """This machine cannot render: MUJOCO_GL names no back end MuJoCo has, or its library
    or device is missing."""


def renderer(model: mujoco.MjModel, height: int, width: int) -> mujoco.Renderer:
    """MuJoCo's offscreen renderer, or one line on why there is none. Only commands that
    render call it, so that a broken or unknown MUJOCO_GL stops nothing else."""
    import mujoco

    from tol.sim import gl

    hint = "offscreen: MUJOCO_GL=egl with libegl1, or MUJOCO_GL=osmesa with libosmesa6"
    if gl.problem:
        raise RenderingUnavailable(f"cannot render: {gl.problem} ({hint})")
    try:
        with warnings.catch_warnings():  # GLFW warns as well as failing: one line is enough
            warnings.simplefilter("ignore")
            return mujoco.Renderer(model, height, width)
    except Exception as e:  # each back end fails its own way: a missing library, no device
        reason = str(e).strip().splitlines()[0] if str(e).strip() else type(e).__name__
        raise RenderingUnavailable(f"cannot render with MUJOCO_GL={os.environ['MUJOCO_GL']}: "
                                   f"{reason} ({hint})") from None


def render_picture(model: mujoco.MjModel, data: mujoco.MjData, root: int, path: str | Path,
                   width: int = PICTURE_SIZE[0], height: int = PICTURE_SIZE[1]) -> Path:
    """Write a PNG of the robot rooted at body ``root``, framed to fit."""
    import cv2
    import mujoco

    mujoco.mj_forward(model, data)
    center, radius = robot_extent(model, data, root)
    cam = overview_camera(center, distance=max(0.3, 2.6 * radius))
    with renderer(model, height, width) as r:
        r.update_scene(data, cam)
        image = r.render()
    with atomic_path(path) as tmp:
        if not cv2.imwrite(str(tmp), cv2.cvtColor(image, cv2.COLOR_RGB2BGR)):
            raise OSError(f"could not write {path}")
    return Path(path)


@contextlib.contextmanager
def _quiet_stderr() -> Iterator[None]:
    """Silence what C code writes to stderr (file descriptor 2) for a moment."""
    sys.stderr.flush()
    saved = os.dup(2)
    devnull = os.open(os.devnull, os.O_WRONLY)
    try:
        os.dup2(devnull, 2)
        yield
    finally:
        os.dup2(saved, 2)
        os.close(saved)
        os.close(devnull)


class TrialFilm:
    """Films a run from a camera that follows one robot; a context manager.

    ``capture(data, step)`` renders one frame; the video (VP9 for ``.webm``, MPEG-4 Part
    2 for ``.mp4``) appears only if the run ends without an error. With ``keep`` (the
    steps to keep) the film is a gait strip instead: those frames side by side in one
    PNG, the picture of a gait.
    """

    def __init__(self, model: mujoco.MjModel, root: int, path: str | Path, fps: float,
                 width: int = VIDEO_SIZE[0], height: int = VIDEO_SIZE[1], distance: float = 1.2,
                 azimuth: float = 225.0, elevation: float = -30.0,
                 keep: frozenset[int] | None = None) -> None:
        self.model, self.root, self.path, self.fps = model, root, Path(path), fps
        self.size = (width, height)
        self.camera = overview_camera((0.0, 0.0, 0.0), distance, azimuth, elevation)
        self.keep = keep
        self.frames: list[np.ndarray] = []
        self._atomic = atomic_path(self.path)

    def __enter__(self) -> TrialFilm:
        import cv2

        w, h = self.size
        self._renderer = renderer(self.model, h, w)  # first: it is what fails
        self._tmp = self._atomic.__enter__()
        self._writer = None
        if self.keep is not None:
            return self
        codec = VIDEO_CODECS.get(self.path.suffix.lower(), VIDEO_CODECS[".mp4"])
        with _quiet_stderr():  # FFmpeg's note that WebM has no codec tags; failure is below
            self._writer = cv2.VideoWriter(str(self._tmp), cv2.VideoWriter_fourcc(*codec),
                                           self.fps, (w, h))
        if not self._writer.isOpened():
            self._renderer.close()
            self._atomic.__exit__(OSError, None, None)
            raise OSError(f"could not open a video writer for {self.path}")
        return self

    def capture(self, data: mujoco.MjData, step: int | None = None) -> None:
        import cv2

        if self.keep is not None and step not in self.keep:
            return
        # follow the robot smoothly: the camera's target moves with the core
        self.camera.lookat[:] = data.xpos[self.root]
        self._renderer.update_scene(data, self.camera)
        frame = self._renderer.render()
        if self._writer is None:
            self.frames.append(frame)
        else:
            self._writer.write(cv2.cvtColor(frame, cv2.COLOR_RGB2BGR))

    def __exit__(self, *exc) -> None:
        import cv2
        import numpy as np

        self._renderer.close()
        if self._writer is not None:
            self._writer.release()
        elif exc[0] is None and not cv2.imwrite(
                str(self._tmp), cv2.cvtColor(np.hstack(self.frames), cv2.COLOR_RGB2BGR)):
            self._atomic.__exit__(OSError, None, None)
            raise OSError(f"could not write {self.path}")
        self._atomic.__exit__(*exc)
