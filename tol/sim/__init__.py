"""Simulation: bodies become MuJoCo models (built with MjSpec), worlds and rendering."""
