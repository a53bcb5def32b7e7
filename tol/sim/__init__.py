"""Simulation: bodies become MuJoCo models (built with MjSpec), worlds and rendering."""

import logging

import mujoco

_log = logging.getLogger("tol.sim")

# MuJoCo prints instability warnings to stderr; a diverging trial is already recorded
# as failed with its reason, so the warning goes to the log instead.
mujoco.set_mju_user_warning(lambda msg: _log.debug("mujoco: %s", msg.strip()))
