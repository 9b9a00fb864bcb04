"""A one-line progress bar with rate and ETA, drawn on a terminal only."""

from __future__ import annotations

import sys
import time
from typing import Callable, TextIO


def format_duration(seconds: float) -> str:
    """``H:MM:SS`` (or ``M:SS`` under an hour); ``--:--`` when unknown."""
    if seconds != seconds or seconds < 0 or seconds == float("inf"):
        return "--:--"
    s = int(round(seconds))
    h, rem = divmod(s, 3600)
    m, s = divmod(rem, 60)
    return f"{h}:{m:02d}:{s:02d}" if h else f"{m}:{s:02d}"


class Progress:
    """``label  412/1000 [#####.....]  41%  12.3 run/s  ETA 0:48`` on one line.

    Parameters
    ----------
    total : int
        Runs in the whole sweep.
    done : int
        Runs already finished before this session (resumed); they do not count
        towards the rate.
    stream : text stream
        Where to draw (default stderr); nothing is drawn unless it is a terminal.
    enabled : bool or None
        Force on or off; None: on when ``stream.isatty()``.
    """

    def __init__(self, total: int, done: int = 0, stream: TextIO | None = None,
                 enabled: bool | None = None, label: str = "sweep", width: int = 28,
                 clock: Callable[[], float] = time.monotonic, min_interval: float = 0.1):
        self.stream = sys.stderr if stream is None else stream
        if enabled is None:
            isatty = getattr(self.stream, "isatty", None)
            enabled = bool(isatty and isatty())
        self.enabled = enabled
        self.total, self.start_done, self.done = total, done, done
        self.label, self.width, self.clock = label, width, clock
        self.min_interval = min_interval
        self.t0 = clock()
        self._last = -float("inf")
        self._drawn = False

    def eta(self) -> float:
        """Seconds left at this session's rate (NaN before the first run)."""
        new = self.done - self.start_done
        if new <= 0:
            return float("nan")
        return (self.total - self.done) * (self.clock() - self.t0) / new

    def line(self) -> str:
        frac = self.done / self.total if self.total else 1.0
        fill = int(frac * self.width)
        bar = "#" * fill + "." * (self.width - fill)
        elapsed = self.clock() - self.t0
        new = self.done - self.start_done
        rate = f"{new / elapsed:.1f} run/s" if new > 0 and elapsed > 0 else "- run/s"
        tail = f"ETA {format_duration(self.eta())}" if self.done < self.total \
            else f"in {format_duration(elapsed)}"
        n = len(str(self.total))
        return (f"{self.label} {self.done:>{n}}/{self.total} [{bar}] {100 * frac:3.0f}%  "
                f"{rate}  {tail}")

    def update(self, n: int = 1) -> None:
        self.done += n
        if not self.enabled:
            return
        now = self.clock()
        if now - self._last >= self.min_interval or self.done >= self.total:
            self._last = now
            self.stream.write("\r" + self.line() + "\x1b[K")
            self.stream.flush()
            self._drawn = True

    def draw(self) -> None:
        """Draw now (e.g. the resumed state, before the first new run)."""
        if self.enabled:
            self.stream.write("\r" + self.line() + "\x1b[K")
            self.stream.flush()
            self._drawn = True

    def close(self) -> None:
        """End the line so later output starts on a fresh one."""
        if self.enabled and self._drawn:
            self.stream.write("\r" + self.line() + "\x1b[K\n")
            self.stream.flush()
            self._drawn = False
