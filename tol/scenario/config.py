"""A scenario's settings: which test, how the robot senses, how long, how often."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Literal

from tol.body.camera import BETA_DEG, IMAGE_SIZE
from tol.core.errors import InputError
from tol.core.settings import MAX_SEED, ConfigError, Node, setting, to_dict
from tol.sim.render import MAX_SIZE, MIN_SIZE, check_size
from tol.trial.config import MAX_DURATION

Scenario = Literal["fixed", "moving", "double"]
SIDES = {"left": -20.0, "ahead": 0.0, "right": 20.0}


@dataclass(frozen=True)
class Settings(Node):
    """A scenario and how it is run."""

    scenario: Scenario = setting("fixed", "'fixed' target, 'moving' target, or 'double' "
                                 "(robot B follows robot A, which follows a target)")
    sensing: Literal["camera", "oracle", "none"] = setting(
        "camera", "'camera': render and detect, as on the robot (the paper's); 'oracle': the "
        "simulator's angle; 'none': no steering (alpha held at 0), the open-loop baseline")
    camera_hz: float | None = setting(
        None, "camera frames per second when slower than the controller; each frame is "
        "acted on one camera period after it was taken (unset: every controller step, at "
        "once)", positive=True, high=100.0)
    duration: float = setting(90.0, "simulated seconds per repetition", positive=True,
                              high=MAX_DURATION)
    reps: int = setting(5, "repetitions, each from a slightly different start", low=1,
                       high=1000)
    seed: int = setting(0, "seed of the starting poses", low=0, high=MAX_SEED)
    target: Literal["left", "ahead", "right"] = setting("ahead", "fixed: the target's side")
    target_angle: float | None = setting(None, "fixed: the target's bearing in degrees, "
                                         "instead of its side")
    distance: float = setting(1.0, "fixed: metres from the robot's start to the target",
                              high=100.0)
    reach: float = setting(0.2, "metres between the core and the target's centre that count "
                           "as reached", positive=True, high=100.0)
    speed: float = setting(0.03, "m/s of the wheeled robot and of the hand-held target",
                           positive=True, high=10.0)
    lead: float = setting(0.35, "metres between a follower's core and what it follows, at "
                          "the start", positive=True, high=10.0)
    start_noise: tuple[float, float] = setting((0.01, 2.0), "start pose noise: metres and "
                                               "degrees", low=0.0, high=180.0)
    camera_size: tuple[int, int] = setting(IMAGE_SIZE, "camera image width and height in "
                                           f"pixels (from {MIN_SIZE[0]}x{MIN_SIZE[1]} to "
                                           f"{MAX_SIZE[0]}x{MAX_SIZE[1]}, as any picture)",
                                           low=min(MIN_SIZE), high=max(MAX_SIZE))

    def check(self) -> None:
        try:
            check_size(*self.camera_size, "the camera image")
        except InputError as e:
            raise ConfigError("camera_size", str(e)) from None
        if self.scenario == "fixed":
            if abs(self.angle) > BETA_DEG:
                raise ConfigError("target_angle", f"the fixed target at {self.angle:g} "
                                  "degrees is outside the camera's field of view "
                                  f"(+-{BETA_DEG} degrees)")
            if not self.distance > self.reach:
                raise ConfigError("distance", "the fixed target must be farther than the "
                                  "reach distance")

    @property
    def angle(self) -> float:
        return SIDES[self.target] if self.target_angle is None else self.target_angle

    def to_dict(self) -> dict[str, Any]:
        return {**to_dict(self), "angle": self.angle}
