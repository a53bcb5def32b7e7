"""``tol view`` as a library call: watch a controller live where there is a display, or
write its 3-D replay page (always, when a page is asked for)."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from tol.core.writing import file_stem, writable_output
from tol.view import DEFAULT_FPS
from tol.view.native import has_display, watch_live
from tol.view.page import trial_settings, write_page
from tol.view.record import check_fps, record_trial
from tol.view.stored import Watched

PAGE_SUFFIX = ".view.html"  # the default page: NAME.view.html in the working folder


@dataclass(frozen=True)
class Shown:
    """What ``tol view`` did: the page it wrote (None when it ran the viewer), the
    replayed fitness (None if the trial failed) and the stored one (None if none)."""

    page: Path | None
    replayed: float | None
    stored: float | None
    failure: str | None = None


def default_page(watched: Watched) -> Path:
    return Path(file_stem(watched.name) + PAGE_SUFFIX)


def view(watched: Watched, page: str | Path | None = None, fps: float = DEFAULT_FPS,
         command: str | None = None, live: bool | None = None) -> Shown:
    """Run ``watched`` in MuJoCo's viewer (``live``; by default where there is a display
    and no ``page`` is named) or write its replay page to ``page`` (default
    :func:`default_page`); ``command`` is what the page says replays it."""
    fps = check_fps(fps)
    if live if live is not None else (page is None and has_display()):
        return Shown(None, watch_live(watched), watched.stored)
    path = writable_output(page or default_page(watched))
    rec = record_trial(watched.body, watched.params, watched.run, fps)
    write_page(path, rec, trial_settings(watched.run), watched.stored, command)
    return Shown(path, rec.fitness, watched.stored, rec.failure)
