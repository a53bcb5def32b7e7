"""Physics settings: one place for timestep, integrator and solver.

The default is chosen for speed and fidelity together: ``tol bench`` measures both the
cost of a trial and how well its fitness ranking agrees with the fine reference
(0.001 s, RK4). See the README for the figures.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Literal

from tol.core.settings import ConfigError, Node, setting

if TYPE_CHECKING:
    import mujoco


@dataclass(frozen=True)
class Physics(Node):
    """How MuJoCo advances the world; or name a profile in its place (physics = "fast")."""

    timestep: float = setting(0.0025, "seconds per physics step", positive=True,
                              low=1e-5, high=0.1)
    # Semi-implicit Euler already treats joint damping implicitly, and the model has no
    # other velocity-dependent forces, so "implicitfast" gives the same trajectories here
    # (checked to 4 digits of fitness) at about 2 % more instructions per step.
    integrator: Literal["Euler", "RK4", "implicit", "implicitfast"] = setting(
        "Euler", "numerical integrator")
    solver: Literal["PGS", "CG", "Newton"] = setting("Newton", "constraint solver")
    iterations: int = setting(20, "solver iterations per step", low=1, high=1000)
    ls_iterations: int = setting(10, "line-search iterations per solver iteration", low=1,
                                high=1000)
    tolerance: float = setting(1e-8, "solver tolerance (0: always run every iteration)",
                               low=0.0, high=1.0)
    cone: Literal["pyramidal", "elliptic"] = setting("pyramidal", "friction cone")
    # dense is faster below ~60 degrees of freedom
    jacobian: Literal["dense", "sparse", "auto"] = setting("dense", "constraint Jacobian")
    # island discovery only costs time for one or two robots
    islands: bool = setting(False, "constraint island discovery")
    # a link has at most a few boxes: its BVH costs more than it saves
    midphase: bool = setting(False, "midphase collision pruning (BVH)")

    @classmethod
    def named(cls, name: str, key: str = "physics") -> Physics:
        """The profile ``name`` (``physics = "fast"`` in a file, ``--set
        learning.trial.physics=fast``): its whole table, stored as such with every run."""
        if name not in PHYSICS_PROFILES:
            raise ConfigError(key, f"unknown physics profile {name!r} (known: "
                              f"{', '.join(PHYSICS_PROFILES)}; or a table of settings)")
        return PHYSICS_PROFILES[name]

    def apply(self, spec: mujoco.MjSpec) -> None:
        """Write these settings into a spec's options."""
        import mujoco

        opt = spec.option
        opt.timestep = self.timestep
        opt.integrator = getattr(mujoco.mjtIntegrator, f"mjINT_{self.integrator.upper()}")
        opt.solver = getattr(mujoco.mjtSolver, f"mjSOL_{self.solver.upper()}")
        opt.iterations = self.iterations
        opt.ls_iterations = self.ls_iterations
        opt.tolerance = self.tolerance
        opt.cone = getattr(mujoco.mjtCone, f"mjCONE_{self.cone.upper()}")
        opt.jacobian = getattr(mujoco.mjtJacobian, f"mjJAC_{self.jacobian.upper()}")
        if not self.islands:
            opt.disableflags |= mujoco.mjtDisableBit.mjDSBL_ISLAND
        if not self.midphase:
            opt.disableflags |= mujoco.mjtDisableBit.mjDSBL_MIDPHASE
        # A diverging simulation must show as NaN in the trajectory (and fail the trial)
        # instead of silently restarting from the initial pose.
        opt.disableflags |= mujoco.mjtDisableBit.mjDSBL_AUTORESET


DEFAULT_PHYSICS = Physics()
REFERENCE_PHYSICS = Physics(timestep=0.001, integrator="RK4")
# "fast": 12 steps per 0.05-s control period and 3 solver (and line-search) iterations, the
# candidate of benchmarks/fast_physics.py that kept Spearman >= 0.95 on the learned gaits of
# every seed robot at >= 1.5 times the speed (experiments/results/fast_physics/); the
# default and every shipped result stay as they are.
FAST_PHYSICS = Physics(timestep=1 / 240, iterations=3, ls_iterations=3)
# The profiles a file may name instead of a table.
PHYSICS_PROFILES = {"default": DEFAULT_PHYSICS, "fast": FAST_PHYSICS,
                    "reference": REFERENCE_PHYSICS}
