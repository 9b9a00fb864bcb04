"""Colours shared by every figure, animation and the replay page, and safe saving."""

from __future__ import annotations

import os
import tempfile

from matplotlib.backends.backend_agg import FigureCanvasAgg

from ..recorder import _file_mode

#: Predator state colours, indexed by state (S0, S1, S2, S3, RETURN).
STATE_COLORS = ("#1f77b4", "#2ca02c", "#ff7f0e", "#d62728", "#7f7f7f")
PREY_COLOR = "#17becf"
ESCAPE_COLOR = "#9467bd"
KILL_COLOR = "#000000"
FOOD_COLOR = "#bcbd22"


def save_figure(fig, path) -> None:
    """Save ``fig`` to ``path`` (format from the suffix) through a temporary file.

    A reader never sees a half-written figure.
    """
    path = os.fspath(path)
    directory = os.path.dirname(os.path.abspath(path))
    suffix = os.path.splitext(path)[1]
    fmt = suffix[1:].lower() or "png"
    FigureCanvasAgg(fig)
    fd, tmp = tempfile.mkstemp(prefix=".tmp-", suffix=suffix, dir=directory)
    try:
        with os.fdopen(fd, "wb") as fh:
            fig.savefig(fh, format=fmt, dpi=110)
        os.chmod(tmp, _file_mode())
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise
