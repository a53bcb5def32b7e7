"""Trials: a body with a controller in a world for a while, scored by the fitness."""
