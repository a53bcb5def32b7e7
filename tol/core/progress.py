"""A progress bar on stderr that costs nothing when nobody watches it.

On a terminal the bar redraws in place, at most a few times a second; otherwise
(a log file, CI) it prints a plain line every tenth of the way.
"""

from __future__ import annotations

import sys
import time
from typing import TextIO

from tol.core.text import counted


class Progress:
    def __init__(self, total: int, label: str, stream: TextIO | None = None,
                 enabled: bool = True) -> None:
        self.total, self.label = max(total, 1), label
        self.stream = stream or sys.stderr
        self.enabled = enabled
        self.tty = self.stream.isatty()
        self.start = time.perf_counter()
        self._last_draw = 0.0
        self._last_tenth = -1

    def update(self, done: int, note: str = "") -> None:
        if not self.enabled:
            return
        now = time.perf_counter()
        frac = min(done / self.total, 1.0)
        elapsed = now - self.start
        eta = time_left(done, self.total - done, elapsed)
        said = f" {note}" if note else ""
        text = (f"{self.label} {done}/{self.total}{said}, {clock(elapsed)} so far, about "
                f"{clock(eta)} left")
        if self.tty:
            if now - self._last_draw < 0.2 and done < self.total:
                return
            self._last_draw = now
            width = 24
            bar = "#" * int(width * frac) + "-" * (width - int(width * frac))
            self.stream.write(f"\r[{bar}] {text}\x1b[K")
        else:
            tenth = int(10 * frac)
            if tenth == self._last_tenth:
                return
            self._last_tenth = tenth
            self.stream.write(text + "\n")
        self.stream.flush()

    def note(self, line: str) -> None:
        """A line of its own before the bar starts (what the work is, an estimate)."""
        if self.enabled:
            self.stream.write(line + "\n")
            self.stream.flush()

    def restart(self) -> None:
        """Start the clock again, once the set-up is done: the time left is then the
        work's own pace."""
        self.start = time.perf_counter()

    def close(self) -> None:
        if self.enabled and self.tty:
            self.stream.write("\n")
            self.stream.flush()


def time_left(done: int, remaining: int, elapsed: float) -> float:
    """Seconds left for ``remaining`` units at the pace of the ``done`` ones so far."""
    return remaining * elapsed / done if done > 0 else 0.0


def clock(seconds: float) -> str:
    """m:ss, or h:mm:ss."""
    m, s = divmod(int(seconds), 60)
    h, m = divmod(m, 60)
    return f"{h}:{m:02d}:{s:02d}" if h else f"{m}:{s:02d}"


def estimate(trials: int, seconds_each: float, workers: int, measured: str) -> str:
    """A long command's first estimate, before it has a pace of its own: its trials at the
    time one trial just took here (``measured`` names that trial), spread over the
    workers. The learners' own time (BO's grows with its evaluations) is not in it; the
    progress lines that follow give the time left at the pace really reached."""
    workers = max(workers, 1)
    return (f"about {clock(trials * seconds_each / workers)} of simulation for {trials} trials "
            f"on {counted(workers, 'worker')} (one {measured} took "
            f"{seconds_each:.2f} s here just now; the learners' own time comes on top)")
