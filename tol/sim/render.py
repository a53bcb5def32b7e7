"""Offscreen rendering (EGL or OSMesa, no display): pictures of bodies and videos of trials."""

from __future__ import annotations

from collections.abc import Iterable
from pathlib import Path

import cv2
import mujoco
import numpy as np

from tol.files import atomic_path


def overview_camera(center: np.ndarray, distance: float, azimuth: float = 135.0,
                    elevation: float = -35.0) -> mujoco.MjvCamera:
    """A free camera looking at ``center`` from above and aside."""
    cam = mujoco.MjvCamera()
    cam.type = mujoco.mjtCamera.mjCAMERA_FREE
    cam.lookat[:] = center
    cam.distance = distance
    cam.azimuth = azimuth
    cam.elevation = elevation
    return cam


def robot_extent(model: mujoco.MjModel, data: mujoco.MjData, root: int) -> tuple[np.ndarray, float]:
    """Centre and radius of the geoms that belong to the subtree of body ``root``."""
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


def render_picture(model: mujoco.MjModel, data: mujoco.MjData, root: int, path: str | Path,
                   width: int = 800, height: int = 600) -> Path:
    """Write a PNG of the robot rooted at body ``root``, framed to fit."""
    mujoco.mj_forward(model, data)
    center, radius = robot_extent(model, data, root)
    cam = overview_camera(center, distance=max(0.3, 2.6 * radius))
    with mujoco.Renderer(model, height, width) as renderer:
        renderer.update_scene(data, cam)
        image = renderer.render()
    with atomic_path(path) as tmp:
        if not cv2.imwrite(str(tmp), cv2.cvtColor(image, cv2.COLOR_RGB2BGR)):
            raise OSError(f"could not write {path}")
    return Path(path)


def write_video(frames: Iterable[np.ndarray], path: str | Path, fps: float) -> Path:
    """Write RGB frames as an MP4 (OpenCV's bundled encoder, no extra dependency)."""
    with atomic_path(path) as tmp:
        writer = None
        try:
            for frame in frames:
                if writer is None:
                    h, w = frame.shape[:2]
                    writer = cv2.VideoWriter(str(tmp), cv2.VideoWriter_fourcc(*"mp4v"), fps,
                                             (w, h))
                    if not writer.isOpened():
                        raise OSError(f"could not open a video writer for {path}")
                writer.write(cv2.cvtColor(frame, cv2.COLOR_RGB2BGR))
        finally:
            if writer is not None:
                writer.release()
    return Path(path)
