"""Physics settings: one place for timestep, integrator and solver.

The default is chosen for speed and fidelity together: ``tol bench`` measures both the
cost of a trial and how well its fitness ranking agrees with the fine reference
(0.001 s, RK4). See the README for the figures.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import mujoco


@dataclass(frozen=True)
class Physics:
    """How MuJoCo advances the world."""

    timestep: float = 0.0025
    # Semi-implicit Euler already treats joint damping implicitly, and the model has no
    # other velocity-dependent forces, so "implicitfast" gives the same trajectories here
    # (checked to 4 digits of fitness) at about 2 % more instructions per step.
    integrator: str = "Euler"  # Euler, RK4, implicit, implicitfast
    solver: str = "Newton"  # PGS, CG, Newton
    iterations: int = 20
    ls_iterations: int = 10
    tolerance: float = 1e-8
    cone: str = "pyramidal"
    jacobian: str = "dense"  # dense, sparse or auto; dense is faster below ~60 dofs
    islands: bool = False  # island discovery only costs time for one or two robots
    midphase: bool = False  # a link has at most a few boxes: its BVH costs more than it saves

    def with_(self, **changes) -> Physics:
        return replace(self, **changes)

    def apply(self, spec: mujoco.MjSpec) -> None:
        """Write these settings into a spec's options."""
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
