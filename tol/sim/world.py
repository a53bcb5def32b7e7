"""The world robots live in: ground and terrain, light and sky, targets and movers.

Morphogenesis, first half of the scene: :func:`new_world` makes the world's ``MjSpec``
(a floor, the terrain ``[world] terrain`` names, a light, a sky); robots are added to it
by :mod:`tol.sim.model`. Terrains:

- ``"flat"``: the floor alone (the paper's world);
- ``"hills"``: a smooth heightfield, smoothed noise ``height`` m from valley to top with
  hills about ``scale`` m across;
- ``"rough"``: a random heightfield, heights uniform in [0, ``height``] m on a grid of
  ``scale`` m, linear between;
- ``"steps"``: square tiles ``width`` m wide, each at a random whole number of steps of
  ``height`` m, up to ``levels`` steps;
- ``"slope"``: the floor tilted by ``angle`` degrees, rising towards North (the robot's
  initial heading, the default target direction);
- ``"module:function"``: a builder of the user's own, called as
  ``function(spec, seed, **options)`` with the world's ``MjSpec`` (add geoms to
  ``spec.worldbody``), the terrain's seed and the ``[world.options]`` table.

The random terrains draw from ``terrain_seed``. Terrain covers a square of
:data:`EXTENT` m around the start; the flat floor goes on beyond it. A robot is spawned
resting on the surface under its start point (:class:`Ground` finds the surface by
casting rays, whatever built it).
"""

from __future__ import annotations

import inspect
import json
import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, Protocol

import numpy as np

from tol.core.errors import InputError
from tol.core.provenance import Source, builtin
from tol.core.registry import call_user, is_user_name
from tol.core.settings import Node, to_dict
from tol.sim.physics import DEFAULT_PHYSICS, Physics
from tol.sim.render import MAX_SIZE
from tol.sim.terrains import EXTENT, TERRAINS, Hills, Rough, Slope, Steps

if TYPE_CHECKING:
    import mujoco

RED = (0.85, 0.05, 0.05, 1.0)
TARGET_RADIUS = 0.05  # m
TARGET_HEIGHT = 0.20  # m
FLOOR_SIZE = 20.0  # m, half the floor's side
FLOOR_FRICTION = (1.0, 0.005, 0.0001)  # sliding, torsional, rolling (MuJoCo's defaults)
LIFT = 0.001  # m a heightfield stands above the floor, so the two never draw over each other
STEP_EDGE = 0.02  # m, the heightfield's grid on steps: how wide a step's edge slopes
TERRAIN_SQUARES = 2.0  # checker repeats per metre on terrain (squares of 0.25 m)
RAY_TOP = 100.0  # m; rays that find the surface start this high


class TerrainSettings(Protocol):
    """The keys of ``[world]`` that say what the ground is like: these, and the table of
    every built-in terrain that has settings (``[world.hills]``, ...;
    :data:`tol.sim.terrains.TERRAINS`)."""

    terrain: str
    terrain_seed: int
    options: dict[str, Any]


@dataclass(frozen=True)
class Terrain:
    """A terrain: how it is built, and the code it comes from."""

    name: str
    # (spec, the world's terrain keys, a generator seeded from terrain_seed); None: flat
    build: Callable[[mujoco.MjSpec, TerrainSettings, np.random.Generator], None] | None
    source: Source
    flat: bool = False  # the paper's world: what scenarios and vision are made for


FLAT = Terrain("flat", None, builtin("flat"), flat=True)


def terrain(fn: Callable[..., None]) -> Terrain:
    """``@terrain`` on a builder ``f(spec, settings, rng)``: built-in terrain
    ``f.__name__`` (declared on :data:`tol.sim.terrains.TERRAINS`), built with its own
    ``[world.NAME]`` table."""
    name = fn.__name__

    def build(spec: mujoco.MjSpec, world: TerrainSettings, rng: np.random.Generator) -> None:
        fn(spec, getattr(world, name), rng)

    return Terrain(name, build, builtin(name))


# -- the built-in terrains ---------------------------------------------------------------


def _grid(step: float) -> int:
    """Points along a side of the terrain square for a grid of about ``step`` m."""
    return math.ceil(2 * EXTENT / step) + 1


def _add_heightfield(spec: mujoco.MjSpec, heights: np.ndarray, top: float) -> None:
    """A square heightfield over the terrain's extent; heights in [0, 1] times ``top``."""
    import mujoco

    n = heights.shape[0]
    spec.add_hfield(name="terrain", size=[EXTENT, EXTENT, top, 0.1], nrow=n, ncol=n,
                    userdata=np.clip(heights, 0.0, 1.0).ravel().tolist())
    spec.worldbody.add_geom(name="terrain", type=mujoco.mjtGeom.mjGEOM_HFIELD,
                            hfieldname="terrain", material="terrain", pos=[0, 0, LIFT],
                            friction=list(FLOOR_FRICTION))


@terrain
def hills(spec: mujoco.MjSpec, c: Hills, rng: np.random.Generator) -> None:
    from scipy.ndimage import gaussian_filter  # here: only hills need it

    step = c.scale / 8  # linear between points an eighth of a hill apart: smooth enough
    noise = gaussian_filter(rng.standard_normal((_grid(step), _grid(step))),
                            sigma=c.scale / (2 * step), mode="wrap")
    lo, hi = noise.min(), noise.max()
    _add_heightfield(spec, (noise - lo) / max(hi - lo, 1e-12), c.height)


@terrain
def rough(spec: mujoco.MjSpec, c: Rough, rng: np.random.Generator) -> None:
    n = _grid(c.scale)
    _add_heightfield(spec, rng.random((n, n)), c.height)


@terrain
def steps(spec: mujoco.MjSpec, c: Steps, rng: np.random.Generator) -> None:
    n = int(2 * EXTENT // c.width)  # whole tiles, centred; the floor beyond
    levels = rng.integers(0, c.levels + 1, size=(n, n))
    points = _grid(STEP_EDGE)
    # each grid point takes the level of the tile it falls in (edges STEP_EDGE m wide);
    # a heightfield, since hundreds of boxes make every physics step's broadphase slow
    tile = np.floor((np.linspace(-EXTENT, EXTENT, points) + n * c.width / 2) / c.width)
    inside = (tile >= 0) & (tile < n)
    index = np.clip(tile, 0, n - 1).astype(int)
    heights = levels[np.ix_(index, index)] * (inside[:, None] & inside[None, :])
    _add_heightfield(spec, heights / c.levels, c.levels * c.height)


@terrain
def slope(spec: mujoco.MjSpec, c: Slope, rng: np.random.Generator) -> None:
    floor = spec.geom("floor")
    a = math.radians(c.angle)
    floor.quat = [math.cos(a / 2), math.sin(a / 2), 0.0, 0.0]  # about x: z = y tan(angle)


def resolve_terrain(name: str) -> Terrain:
    """The terrain a name means; one line if it is unknown or its code does not load."""
    if (known := TERRAINS.get(name)) is not None:
        return known
    fn, source = TERRAINS.resolve(name)

    def build(spec: mujoco.MjSpec, world: TerrainSettings, rng: np.random.Generator) -> None:
        _check_call(fn, name, world.options)
        call_user(f"terrain {name}, building the world,", fn, spec, world.terrain_seed,
                  **world.options)

    return Terrain(name, build, source)


def check_builder(name: str, options: dict[str, Any]) -> None:
    """A user's builder must take ``(spec, seed, **options)``, before anything runs."""
    if is_user_name(name):
        _check_call(TERRAINS.resolve(name)[0], name, options)


def _check_call(fn: Callable[..., Any], name: str, options: dict[str, Any]) -> None:
    try:
        inspect.signature(fn).bind(None, 0, **options)
    except (TypeError, ValueError) as e:
        raise InputError(f"terrain {name} cannot be called as "
                         f"{name.partition(':')[2]}(spec, seed, **world.options): {e}") from None


# -- the world -------------------------------------------------------------------------------


def new_world(physics: Physics = DEFAULT_PHYSICS,
              world: TerrainSettings | None = None) -> mujoco.MjSpec:
    """An empty world: a floor with friction 1 and the terrain, a light and a sky."""
    import mujoco

    spec = mujoco.MjSpec()
    spec.modelname = "tol"
    spec.compiler.degree = False
    physics.apply(spec)
    spec.visual.headlight.ambient = [0.35, 0.35, 0.35]
    spec.visual.headlight.diffuse = [0.5, 0.5, 0.5]
    spec.visual.quality.shadowsize = 1024
    spec.visual.global_.offwidth, spec.visual.global_.offheight = MAX_SIZE  # pictures' limit
    spec.add_texture(name="grid", type=mujoco.mjtTexture.mjTEXTURE_2D,
                     builtin=mujoco.mjtBuiltin.mjBUILTIN_CHECKER, width=256, height=256,
                     rgb1=[0.55, 0.56, 0.58], rgb2=[0.62, 0.63, 0.65])
    spec.add_texture(name="sky", type=mujoco.mjtTexture.mjTEXTURE_SKYBOX,
                     builtin=mujoco.mjtBuiltin.mjBUILTIN_GRADIENT, width=64, height=64,
                     rgb1=[0.75, 0.82, 0.9], rgb2=[0.95, 0.95, 0.95])
    mat = spec.add_material(name="floor", texrepeat=[FLOOR_SIZE, FLOOR_SIZE])
    mat.textures[mujoco.mjtTextureRole.mjTEXROLE_RGB] = "grid"
    # terrain: the same checker, its squares a fixed size whatever the geom's
    mat = spec.add_material(name="terrain", texrepeat=[TERRAIN_SQUARES, TERRAIN_SQUARES],
                            texuniform=True, rgba=[0.85, 0.82, 0.75, 1.0])
    mat.textures[mujoco.mjtTextureRole.mjTEXROLE_RGB] = "grid"
    spec.worldbody.add_geom(name="floor", type=mujoco.mjtGeom.mjGEOM_PLANE,
                            size=[FLOOR_SIZE, FLOOR_SIZE, 0.1], material="floor",
                            friction=list(FLOOR_FRICTION))
    spec.worldbody.add_light(name="sun", pos=[0, 0, 6], dir=[0.2, 0.3, -1],
                             type=mujoco.mjtLightType.mjLIGHT_DIRECTIONAL,
                             diffuse=[0.6, 0.6, 0.6], castshadow=True)
    if world is not None:
        terrain = resolve_terrain(world.terrain)
        if terrain.build is not None:
            rng = np.random.default_rng([world.terrain_seed, 0x7E22])
            before = _options(spec)
            terrain.build(spec, world, rng)
            changed = [f"{k} {v} -> {after}" for k, v in before.items()
                       if (after := _options(spec)[k]) != v]
            if changed:  # the trial's physics are tol's settings, stored with the run
                raise InputError(f"terrain {terrain.name} changed the physics options "
                                 f"({'; '.join(changed)}): a terrain adds to the world, "
                                 "[learning.trial.physics] sets how it moves")
    return spec


def _options(spec: mujoco.MjSpec) -> dict[str, Any]:
    """A spec's physics options (time step, gravity, solver, flags, ...) as plain values."""
    opt = spec.option
    return {k: np.asarray(getattr(opt, k)).tolist() for k in dir(opt)
            if not k.startswith("_") and not callable(getattr(opt, k))}


def terrain_key(world: TerrainSettings | None) -> str:
    """What decides the ground: the keys of :class:`TerrainSettings`, as text."""
    if world is None:
        return "flat"
    keys = ("terrain", "terrain_seed", *TERRAINS.tables(), "options")
    return json.dumps({k: _plain(getattr(world, k)) for k in keys}, sort_keys=True)


def _plain(value: Any) -> Any:
    return to_dict(value) if isinstance(value, Node) else value


class Ground:
    """The ground alone, compiled: where its surface is under points (cast rays, so any
    builder's terrain works)."""

    def __init__(self, world: TerrainSettings | None) -> None:
        import mujoco

        self.flat = world is None or resolve_terrain(world.terrain).flat
        spec = new_world(DEFAULT_PHYSICS, world)  # a builder's own failure is its line
        try:
            self.model = spec.compile()
        except ValueError as e:  # MuJoCo's compiler: only a builder's additions can fail
            raise InputError(f"terrain {world.terrain if world else 'flat'} built a world "
                             f"MuJoCo cannot compile ({e})".replace("\n", " ")) from None
        self.data = mujoco.MjData(self.model)
        mujoco.mj_forward(self.model, self.data)
        self._geomid = np.zeros(1, dtype=np.int32)
        edge = np.linspace(-EXTENT, EXTENT, 33)
        grid = np.stack(np.meshgrid(edge, edge), axis=-1).reshape(-1, 2)
        self.lowest = 0.0 if self.flat else float(self.heights(grid).min())

    def heights(self, xy: np.ndarray) -> np.ndarray:
        """The surface's height under each (x, y) (-inf where there is none)."""
        import mujoco

        xy = np.atleast_2d(np.asarray(xy, dtype=float))
        if self.flat:
            return np.zeros(len(xy))
        out = np.empty(len(xy))
        for i, (x, y) in enumerate(xy):
            d = mujoco.mj_ray(self.model, self.data, np.array([x, y, RAY_TOP]),
                              np.array([0.0, 0.0, -1.0]), None, 1, -1, self._geomid)
            out[i] = RAY_TOP - d if d >= 0 else -np.inf
        return out


_GROUNDS: dict[str, Ground] = {}
_GROUNDS_KEPT = 16


def ground_of(world: TerrainSettings | None) -> Ground:
    """The ground of a world, made once per distinct terrain in a process."""
    key = terrain_key(world)
    if key not in _GROUNDS:
        if len(_GROUNDS) >= _GROUNDS_KEPT:
            _GROUNDS.clear()
        _GROUNDS[key] = Ground(world)
    return _GROUNDS[key]


def check_flat(world: TerrainSettings | None, what: str) -> None:
    """Scenarios and vision are made for the paper's flat world: refuse others in one line."""
    if world is not None and not resolve_terrain(world.terrain).flat:
        raise InputError(f"{what} runs on flat ground only, not on terrain "
                         f"{world.terrain!r}: set world.terrain = \"flat\"")


def add_target(spec: mujoco.MjSpec, name: str = "target", xy: tuple[float, float] = (0.0, 1.0),
               radius: float = TARGET_RADIUS, height: float = TARGET_HEIGHT,
               rgba: tuple[float, float, float, float] = RED, solid: bool = False) -> str:
    """A red cylinder standing on the floor; a mocap body so scripts can move it.

    With ``solid`` robots bump into it (a moving target they catch up with); otherwise
    they pass through (a fixed target, whose run ends once it is reached).
    """
    import mujoco

    body = spec.worldbody.add_body(name=name, pos=[xy[0], xy[1], 0.0], mocap=True)
    body.add_geom(name=f"{name}/geom", type=mujoco.mjtGeom.mjGEOM_CYLINDER,
                  size=[radius, height / 2, 0], pos=[0, 0, height / 2 + 0.002 * solid],
                  rgba=list(rgba), contype=int(solid), conaffinity=int(solid))
    return name
