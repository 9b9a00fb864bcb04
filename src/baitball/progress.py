"""Progress bars on stderr, drawn by tqdm, for runs, renders and sweeps.

A bar is drawn only when its stream is a terminal and ``quiet`` is not set, so logs,
pipes and CI stay clean. Two forms:

* :func:`progress_bar` (``baitball run``, its figures, ``plot``, ``animate``): a
  callable taking the fraction done, the form :func:`baitball.recorder.simulate` and
  the renderers call back with, ``run [#####-----]  50%  00:01``. It appears only once
  the task has lasted ``delay`` seconds (default 1 s, or the environment variable
  ``BAITBALL_PROGRESS_DELAY``), so quick tasks print nothing.
* :func:`count_bar` (``baitball sweep``): runs done of a total, with the rate and ETA of
  this session's runs (those found done on resume do not count),
  ``sweep 412/1000 [###.....]  41%  12.30 run/s  ETA 00:48``.

Both are context managers; leaving one ends its line (if it was ever drawn).

Example
-------
>>> with progress_bar("run", quiet=True) as bar:   # doctest: +SKIP
...     runs = simulate(cfg, 0, progress=bar)
"""

from __future__ import annotations

import os
import sys
from typing import TextIO

from tqdm import tqdm

__all__ = ["Progress", "count_bar", "progress_bar"]


def _default_delay() -> float:
    try:
        return max(0.0, float(os.environ.get("BAITBALL_PROGRESS_DELAY", "1.0")))
    except ValueError:
        return 1.0


def _enabled(stream: TextIO, quiet: bool) -> bool:
    if quiet:
        return False
    try:
        return bool(stream.isatty())
    except (AttributeError, ValueError):  # closed or not a real stream
        return False


def _shape(stream: TextIO) -> dict:
    """tqdm's ``ncols`` and ``nrows``: the terminal's, less one as tqdm counts them.

    A terminal that reports no size (a pseudo-terminal whose size was never set) would
    make tqdm draw nothing (it takes 0 columns as -1 and trims the line to that): there
    the line is never trimmed and the rows are tqdm's default, 20."""
    try:
        cols, rows = os.get_terminal_size(stream.fileno())
    except (AttributeError, OSError, ValueError):
        cols = rows = 0
    return {"ncols": cols - 1 if cols > 1 else 1 << 10, "nrows": rows - 1 if rows > 1 else 20}


class _Bar(tqdm):
    # no tqdm monitor thread: a bar lives in processes that go on to fork workers
    monitor_interval = 0


class Progress(_Bar):
    """A bar over the fraction done in [0, 1]: call it with the fraction (clipped)."""

    def __call__(self, fraction: float) -> None:
        self.n = min(max(float(fraction), 0.0), 1.0)
        self.update(0)  # redraws if due (tqdm's mininterval and delay)


def progress_bar(label: str, quiet: bool = False, stream: TextIO | None = None,
                 delay: float | None = None) -> Progress:
    """A :class:`Progress` on ``stream`` (stderr), silent when ``quiet`` is set or the
    stream is not a terminal, drawn once ``delay`` seconds (see above) have passed."""
    stream = sys.stderr if stream is None else stream
    return Progress(total=1.0, desc=label, file=stream, **_shape(stream),
                    disable=not _enabled(stream, quiet),
                    delay=_default_delay() if delay is None else delay, miniters=0,
                    bar_format="{desc} [{bar:30}] {percentage:3.0f}%  {elapsed}", ascii="-#")


def count_bar(label: str, total: int, done: int = 0, quiet: bool = False,
              stream: TextIO | None = None, unit: str = "run") -> tqdm:
    """A bar of ``total`` items of which ``done`` were finished before this session;
    ``update(n)`` adds ``n``. Drawn at once; silent when ``quiet`` is set or ``stream``
    (stderr) is not a terminal."""
    stream = sys.stderr if stream is None else stream
    return _Bar(total=total, initial=done, desc=label, file=stream, **_shape(stream),
                disable=not _enabled(stream, quiet), unit=f" {unit}", miniters=0,
                smoothing=0,  # the rate is this session's average: a steady ETA
                bar_format="{desc} {n_fmt}/{total_fmt} [{bar:28}] {percentage:3.0f}%  "
                           "{rate_noinv_fmt}  ETA {remaining}", ascii=".#")
