"""What a trial needs besides the body and the weights: its settings and its world."""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import Any, Literal

from tol.brain.registry import BRAINS, DEFAULT_BRAIN, CPGUpdate, check_brain_name
from tol.core.errors import InputError
from tol.core.registry import is_user_name
from tol.core.settings import MAX_SEED, ConfigError, Node, flatten, override, setting, tables_after
from tol.sim.physics import PHYSICS_PROFILES, Physics
from tol.sim.terrains import TERRAINS, check_terrain_name
from tol.trial.registry import TASKS, check_task_name

NEWBORN_TERRAIN, TRIAL_TERRAIN = 0x7E5, 0x7E6  # random streams of resampled terrain seeds
MAX_DURATION = 3600.0  # s; a longer trial is almost surely a typo


@dataclass(frozen=True)
class TrialConfig(Node):
    """One trial: its length, the controller's clock and brain mapping, the physics."""

    duration: float = setting(60.0, "simulated seconds per trial", positive=True,
                              high=MAX_DURATION)
    control_hz: float = setting(20.0, "controller updates per second (also the trajectory "
                                "rate)", positive=True, high=100.0)
    cpg_update: CPGUpdate = setting("exact", "CPG step: 'exact' (matrix exponential) or "
                                    "'literal' (the paper's Euler step)")
    hz_per_weight: float = setting(1.0, "oscillation frequency of a weight of 1, in Hz",
                                   positive=True, high=100.0)
    weight_range: tuple[float, float] = setting((-1.0, 1.0), "CPG weights that the unit "
                                                "cube [0, 1] maps onto", low=-100.0,
                                                high=100.0)
    brain: str = setting(DEFAULT_BRAIN, "the controller: "
                         f"{', '.join(map(repr, BRAINS.names()))} or 'module:Name' for your "
                         "own (see tol.brain.brains)")
    physics: Physics = setting(Physics, "how MuJoCo advances the world: this table, or a "
                               f"profile's name ({', '.join(PHYSICS_PROFILES)})")

    def check(self) -> None:
        try:
            check_brain_name(self.brain)
        except InputError as e:
            raise ConfigError("brain", str(e)) from None
        lo, hi = self.weight_range
        if not lo < hi:
            raise ConfigError("weight_range", f"must be [low, high] with low < high, got "
                              f"{list(self.weight_range)}")
        spc = 1.0 / (self.control_hz * self.physics.timestep)
        if round(spc) < 1 or abs(spc - round(spc)) > 1e-6 * spc:
            raise ConfigError("control_hz", f"the control period 1/{self.control_hz:g} s is "
                              f"not a whole number of {self.physics.timestep:g} s physics "
                              "steps")
        if self.n_controls < 1:
            raise ConfigError("duration", f"{self.duration:g} s is shorter than one "
                              f"controller step (1/{self.control_hz:g} s)")

    @property
    def steps_per_control(self) -> int:
        return round(1.0 / (self.control_hz * self.physics.timestep))

    @property
    def n_controls(self) -> int:
        return round(self.duration * self.control_hz)


@tables_after("terrain_seed", ((name, node, about)
                               for name, (node, about) in TERRAINS.tables().items()))
class WorldConfig(Node):
    """The task's world: what the robots are asked to do, and the ground they do it on.
    Besides these keys, one table per built-in terrain with settings (``[world.hills]``,
    ...), derived from the terrain registry."""

    target_angle: float = setting(0.0, "direction to walk, degrees clockwise from the initial "
                                  "heading", low=-360.0, high=360.0)
    task: str = setting(TASKS.default, f"the fitness: {', '.join(map(repr, TASKS.names()))} or "
                        "'module:function' for your own")
    terrain: str = setting(TERRAINS.default, "the ground: "
                           f"{', '.join(map(repr, TERRAINS.names()))} or 'module:function' "
                           "for your own builder")
    terrain_seed: int = setting(0, "the random terrains' seed", low=0, high=MAX_SEED)
    options: dict[str, Any] = setting(dict, "a terrain builder of your own: the keyword "
                                      "arguments it is called with")
    resample: Literal["never", "newborn", "trial"] = setting(
        "never", "the random terrains' seed: terrain_seed always, or drawn (from the run's "
        "seed) for every newborn or every trial")
    changes: tuple[dict[str, Any], ...] = setting(
        (), "an experiment's world at later generations: [[world.changes]] with generation "
        "= N and the [world] keys that change then (the others keep their values)")

    def check(self) -> None:
        for key, check in (("task", check_task_name), ("terrain", check_terrain_name)):
            try:
                check(getattr(self, key))
            except InputError as e:
                raise ConfigError(key, str(e)) from None
        if self.options and not is_user_name(self.terrain):
            raise ConfigError("options", f"only for a terrain builder of your own "
                              f"(module:function), not {self.terrain!r}")
        seen: set[int] = set()
        for i, change in enumerate(self.changes):
            where = f"changes[{i}]"
            g = change.get("generation")
            if isinstance(g, bool) or not isinstance(g, int) or g < 1:
                raise ConfigError(f"{where}.generation", f"must be a generation from 1 on, got "
                                  f"{g!r}")
            if g in seen:
                raise ConfigError(f"{where}.generation", f"two changes at generation {g}")
            seen.add(g)
            if "changes" in change:
                raise ConfigError(f"{where}.changes", "a change cannot hold changes")
            try:
                self.at(g)
            except ConfigError as e:
                raise ConfigError(f"{where}.{e.key}", e.message) from None

    def check_parts(self) -> None:
        """Every task and terrain of this world and of its schedule loads, and every builder
        of the user's builds a world that compiles and keeps tol's physics: one line if
        not, before anything is stored (not at the generation that first needs it)."""
        from tol.sim.world import check_builder, ground_of  # here: they load the parts
        from tol.trial.task import resolve_task

        worlds = [self, *(self.at(c["generation"]) for c in self.changes)]
        for world in worlds:
            resolve_task(world.task)
            check_builder(world.terrain, world.options)
            if is_user_name(world.terrain):
                ground_of(world)

    def at(self, generation: int) -> WorldConfig:
        """The world of a generation: every change up to it applied in order, no changes
        left (what a newborn of that generation learns in)."""
        world = replace(self, changes=())
        for change in sorted(self.changes, key=lambda c: c["generation"]):
            if change["generation"] <= generation:
                keys = {k: v for k, v in flatten(change).items() if k != "generation"}
                world = override(world, keys)
        return world

    def for_run(self, seed: int) -> WorldConfig:
        """The world one learning run with this ``seed`` learns in: with ``resample =
        "newborn"`` its own terrain seed, drawn from ``seed`` (then fixed)."""
        if self.resample != "newborn":
            return self
        import numpy as np  # here: the tree is read by every --help

        drawn = int(np.random.SeedSequence([seed, NEWBORN_TERRAIN]).generate_state(1, np.uint64)[0])
        return replace(self, terrain_seed=drawn % (MAX_SEED + 1), resample="never")

    def trial_seeds(self, seed: int, first: int, n: int) -> list[int] | None:
        """With ``resample = "trial"``, the terrain seed of each of ``n`` trials from index
        ``first`` of a run with this ``seed``; else None (every trial on terrain_seed)."""
        if self.resample != "trial":
            return None
        import numpy as np  # here: the tree is read by every --help

        return [int(np.random.SeedSequence([seed, TRIAL_TERRAIN, first + i])
                    .generate_state(1, np.uint64)[0]) % (MAX_SEED + 1) for i in range(n)]
