"""The robot's eye: offscreen renders of a core camera, and the pixel-column-to-angle formula.

The core camera is a Raspberry Pi camera v2 (62.2 degrees horizontal field of view).
MuJoCo cameras take a vertical field of view, so the render sets the camera's fovy for
the chosen image aspect: the horizontal field of view, which the angle formula relies
on, stays 62.2 degrees at any resolution.

Rendering here is software (llvmpipe under EGL on this machine), so the defaults are
chosen for speed: a 160x120 image, no multisampling, no shadows unless asked for. At
that size a render without shadows takes about 4-5 ms, with shadows about 10 ms.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np

from tol.body.camera import HFOV_DEG, IMAGE_SIZE, vertical_fov
from tol.brain.steering import BETA_DEG
from tol.sim.render import renderer

if TYPE_CHECKING:
    import mujoco

DEFAULT_WIDTH, DEFAULT_HEIGHT = IMAGE_SIZE
SHADOW_MAP = 256  # texels; the world's 1024 costs ~3x more per frame in software GL
HIDDEN_Z = -1000.0  # where hidden geoms go: under the opaque floor, beyond any shadow
NEAR = 0.01  # m, near clipping distance of the robot camera


def focal_pixels(n_columns: int, beta_deg: float = BETA_DEG) -> float:
    """F = (Nc / 2) / tan(beta): the focal length in pixels of a pinhole camera."""
    return (n_columns / 2) / math.tan(math.radians(beta_deg))


def angle_from_column(x: float | np.ndarray, n_columns: int,
                      beta_deg: float = BETA_DEG) -> float | np.ndarray:
    """alpha = degrees(atan((x - Nc/2) / F)): negative left of centre, positive right.

    ``x`` is a continuous column coordinate: 0 is the left edge of the image, Nc the
    right edge, so the edges give -beta and +beta. (The paper's printed formula divides
    by pi * 180 instead of multiplying by 180 / pi; this is the corrected one.)
    """
    f = focal_pixels(n_columns, beta_deg)
    alpha = np.degrees(np.arctan((np.asarray(x, dtype=float) - n_columns / 2) / f))
    return float(alpha) if np.ndim(alpha) == 0 else alpha


def column_from_angle(alpha_deg: float | np.ndarray, n_columns: int,
                      beta_deg: float = BETA_DEG) -> float | np.ndarray:
    """The inverse of :func:`angle_from_column`."""
    f = focal_pixels(n_columns, beta_deg)
    x = n_columns / 2 + f * np.tan(np.radians(np.asarray(alpha_deg, dtype=float)))
    return float(x) if np.ndim(x) == 0 else x


def subtree_geoms(model: mujoco.MjModel, root: int) -> np.ndarray:
    """Ids of the geoms of body ``root`` and of every body below it (a whole robot)."""
    inside = np.zeros(model.nbody, dtype=bool)
    for b in range(model.nbody):  # parents come before children in MuJoCo's body order
        inside[b] = b == root or (b > 0 and inside[model.body_parentid[b]])
    return np.flatnonzero(inside[model.geom_bodyid])


@dataclass
class RobotCamera:
    """One offscreen renderer for one model, kept because creating one takes ~0.2 s.

    ``render`` draws what the camera ``camera`` sees, with the geoms in ``hide`` left
    out (they are moved under the floor in the scene, so they cast no shadow either).
    """

    model: mujoco.MjModel
    width: int = DEFAULT_WIDTH
    height: int = DEFAULT_HEIGHT
    shadows: bool = False
    _renderer: mujoco.Renderer | None = field(default=None, repr=False)

    def __post_init__(self) -> None:
        q = self.model.vis.quality
        saved = q.offsamples, q.shadowsize
        # the renderer reads these once, when it builds its GL context
        q.offsamples, q.shadowsize = 0, SHADOW_MAP
        try:
            self._renderer = renderer(self.model, self.height, self.width)
        finally:
            q.offsamples, q.shadowsize = saved

    def _update(self, data: mujoco.MjData, camera: int, hide: np.ndarray | None) -> None:
        import mujoco
        if self._renderer is None:
            raise RuntimeError("the camera is closed")
        m = self.model
        fovy, znear = m.cam_fovy[camera], m.vis.map.znear
        m.cam_fovy[camera] = vertical_fov(HFOV_DEG, self.width / self.height)
        # MuJoCo clips at znear * extent, and the extent grows with the world: a world
        # 14 m across would hide the floor and a target closer than 0.14 m
        m.vis.map.znear = NEAR / max(m.stat.extent, 1e-6)
        try:
            self._renderer.update_scene(data, camera=camera)
        finally:
            m.cam_fovy[camera], m.vis.map.znear = fovy, znear
        scene = self._renderer.scene
        scene.flags[mujoco.mjtRndFlag.mjRND_SHADOW] = self.shadows
        if hide is not None and len(hide):
            geom = int(mujoco.mjtObj.mjOBJ_GEOM)
            hidden = set(hide.tolist())
            for i in range(scene.ngeom):
                g = scene.geoms[i]
                if g.objtype == geom and g.objid in hidden:
                    g.pos[2] = HIDDEN_Z

    def render(self, data: mujoco.MjData, camera: int,
               hide: np.ndarray | None = None) -> np.ndarray:
        """An RGB image (height, width, 3), uint8, row 0 at the top."""
        self._update(data, camera, hide)
        return self._renderer.render()

    def segment(self, data: mujoco.MjData, camera: int,
                hide: np.ndarray | None = None) -> np.ndarray:
        """Per pixel the id of the geom seen there, -1 for none (ground truth for datasets)."""
        import mujoco
        self._update(data, camera, hide)
        self._renderer.enable_segmentation_rendering()
        try:
            seg = self._renderer.render()
        finally:
            self._renderer.disable_segmentation_rendering()
        ids = seg[..., 0].copy()
        ids[seg[..., 1] != int(mujoco.mjtObj.mjOBJ_GEOM)] = -1
        return ids

    def close(self) -> None:
        if self._renderer is not None:
            self._renderer.close()
            self._renderer = None

    def __enter__(self) -> RobotCamera:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()
