"""A one-line progress bar on stderr for runs and renders.

The bar appears only once a task has lasted ``delay`` seconds (default 1 s, or the
environment variable ``BAITBALL_PROGRESS_DELAY``), so quick tasks print nothing, and
never when ``quiet`` is set or the stream is not a terminal (logs and pipes stay
clean). It is a callable taking the fraction done, the form
:func:`baitball.recorder.simulate` calls back with.

Example
-------
>>> with progress_bar("run", quiet=True) as bar:   # doctest: +SKIP
...     runs = simulate(cfg, 0, progress=bar)
"""

from __future__ import annotations

import os
import sys
import time
from typing import Callable, TextIO

__all__ = ["Progress", "progress_bar"]


def _default_delay() -> float:
    try:
        return max(0.0, float(os.environ.get("BAITBALL_PROGRESS_DELAY", "1.0")))
    except ValueError:
        return 1.0


class Progress:
    """Progress bar ``label [#####-----]  50%  1.2 s`` redrawn in place.

    Parameters
    ----------
    label : str
        What is in progress (``run``, ``figures``, ``animate``...).
    enabled : bool
        False draws nothing at all.
    stream : text stream
        Where to draw (stderr by default).
    delay : float, optional
        Seconds before the first draw; default ``BAITBALL_PROGRESS_DELAY`` or 1.
    clock : callable
        Monotonic time source in seconds (injectable for tests).
    width : int
        Number of cells of the bar.
    """

    def __init__(self, label: str, enabled: bool = True, stream: TextIO | None = None,
                 delay: float | None = None, clock: Callable[[], float] = time.monotonic,
                 width: int = 30):
        self.label = label
        self.enabled = enabled
        self.stream = stream if stream is not None else sys.stderr
        self.delay = _default_delay() if delay is None else delay
        self.clock = clock
        self.width = width
        self.start = clock()
        self.fraction = 0.0
        self.shown = False       # drawn at least once
        self._last_draw = None   # time and cells of the last draw (throttling)

    def __call__(self, fraction: float) -> None:
        """Record the fraction done (clipped to [0, 1]) and redraw if due."""
        self.fraction = min(max(float(fraction), 0.0), 1.0)
        if not self.enabled:
            return
        now = self.clock()
        if now - self.start < self.delay:
            return
        cells = int(self.fraction * self.width)
        if self._last_draw is not None:
            t_last, cells_last = self._last_draw
            if cells == cells_last and now - t_last < 0.2:
                return
        self._draw(now, cells)

    def _draw(self, now: float, cells: int) -> None:
        bar = "#" * cells + "-" * (self.width - cells)
        self.stream.write(f"\r{self.label} [{bar}] {100 * self.fraction:3.0f}%  "
                          f"{now - self.start:.1f} s")
        self.stream.flush()
        self.shown = True
        self._last_draw = (now, cells)

    def close(self) -> None:
        """Draw the final state and end the line (only if the bar was ever shown)."""
        if self.enabled and self.shown:
            self._draw(self.clock(), int(self.fraction * self.width))
            self.stream.write("\n")
            self.stream.flush()
        self.enabled = False

    def __enter__(self) -> "Progress":
        return self

    def __exit__(self, *exc) -> None:
        self.close()


def progress_bar(label: str, quiet: bool = False, stream: TextIO | None = None,
                 **kwargs) -> Progress:
    """A :class:`Progress` on ``stream`` (stderr) that is silent when ``quiet`` is set or
    the stream is not a terminal."""
    stream = stream if stream is not None else sys.stderr
    try:
        tty = bool(stream.isatty())
    except (AttributeError, ValueError):  # closed or not a real stream
        tty = False
    return Progress(label, enabled=tty and not quiet, stream=stream, **kwargs)
