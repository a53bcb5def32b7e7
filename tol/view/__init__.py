"""Watching a trial in 3-D: ``tol view``.

:mod:`tol.view.record` replays a controller's trial (the very rollout that was scored) and
records every moving body's pose; :mod:`tol.view.page` writes that recording into a
self-contained HTML page (three.js inside, no network needed); :mod:`tol.view.native`
runs the trial live in MuJoCo's own viewer where there is a display.
"""

# A replay page's frame rate: the default, and the most it may record. Here, where the
# command line reads them without loading MuJoCo.
DEFAULT_FPS = 30.0
MAX_FPS = 240.0
