"""What a trial needs besides the body and the weights."""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, field, replace
from typing import Any

from tol.brain.cpg import CPG, CPGNetwork
from tol.errors import InputError
from tol.sim.physics import DEFAULT_PHYSICS, Physics

MAX_DURATION = 3600.0  # s; a longer trial is almost surely a typo


@dataclass(frozen=True)
class TrialConfig:
    """Duration, controller, physics and the task's target direction."""

    duration: float = 60.0  # simulated seconds
    control_hz: float = 20.0  # controller updates per second; also the trajectory rate
    gamma_deg: float = 0.0  # target direction, degrees clockwise from the initial heading
    cpg_update: str = "exact"  # "exact" (matrix exponential) or "literal" (the paper's)
    hz_per_weight: float = 1.0
    weight_range: tuple[float, float] = (-1.0, 1.0)
    physics: Physics = field(default_factory=lambda: DEFAULT_PHYSICS)

    def __post_init__(self) -> None:
        if not (math.isfinite(self.duration) and 0 < self.duration <= MAX_DURATION):
            raise InputError(f"the trial duration must be between 0 and {MAX_DURATION:g} s, "
                             f"got {self.duration}")
        if not (math.isfinite(self.control_hz) and self.control_hz > 0):
            raise InputError(f"control_hz must be positive, got {self.control_hz}")
        if not math.isfinite(self.gamma_deg):
            raise InputError(f"the target direction must be a number of degrees, "
                             f"got {self.gamma_deg}")
        spc = 1.0 / (self.control_hz * self.physics.timestep)
        if abs(spc - round(spc)) > 1e-6:
            raise ValueError(f"the control period 1/{self.control_hz} s is not a whole number "
                             f"of {self.physics.timestep} s physics steps")

    @property
    def steps_per_control(self) -> int:
        return round(1.0 / (self.control_hz * self.physics.timestep))

    @property
    def n_controls(self) -> int:
        return round(self.duration * self.control_hz)

    def cpg(self, network: CPGNetwork) -> CPG:
        """The brain recipe these settings give a network."""
        return CPG(network, self.control_hz, self.hz_per_weight, self.cpg_update,
                   self.weight_range)

    def with_(self, **changes: Any) -> TrialConfig:
        return replace(self, **changes)

    def to_dict(self) -> dict[str, Any]:
        return asdict(self)

    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> TrialConfig:
        data = dict(data)
        if "physics" in data:
            data["physics"] = Physics(**data["physics"])
        if "weight_range" in data:
            data["weight_range"] = tuple(data["weight_range"])
        return cls(**data)
