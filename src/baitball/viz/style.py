"""Colours shared by every figure, animation and the replay page, and safe saving."""

from __future__ import annotations

import io
from pathlib import Path

from matplotlib.backends.backend_agg import FigureCanvasAgg

from ..recorder import atomic_write

#: Predator state colours, indexed by state (S0, S1, S2, S3, RETURN).
STATE_COLORS = ("#1f77b4", "#2ca02c", "#ff7f0e", "#d62728", "#7f7f7f")
#: Legend labels of the predator states (paper Table I), indexed like STATE_COLORS.
STATE_LABELS = ("S0 chase", "S1 encircle", "S2 trap", "S3 attack", "RETURN")
PREY_COLOR = "#17becf"
ESCAPE_COLOR = "#9467bd"
KILL_COLOR = "#000000"
FOOD_COLOR = "#bcbd22"
#: Estimates: the prey's food estimates w_k, the predators' centre of gravity x^g_l.
FOOD_EST_COLOR = "#8c564b"
COG_EST_COLOR = "#e377c2"
#: The true centre of gravity of the active prey and the encircle orbit of radius r2.
COG_COLOR = "#555555"
ORBIT_COLOR = "#2ca02c"
#: Obstacles: a muted warm grey fill under everything else, a darker edge.
OBSTACLE_COLOR = "#d3cdc1"
OBSTACLE_EDGE = "#a39b8c"

#: Figure formats written by default: a raster for viewing, a vector for papers.
DEFAULT_FORMATS = ("png", "svg")
FORMATS = ("png", "svg", "pdf")


# No creation date in the vector formats: the same run gives the same bytes.
_NO_DATE = {"svg": {"Date": None}, "pdf": {"CreationDate": None}}


def palette() -> dict:
    """Every colour by name, for the animation and the replay page."""
    return {"states": list(STATE_COLORS), "state_labels": list(STATE_LABELS),
            "prey": PREY_COLOR, "escaped": ESCAPE_COLOR, "killed": KILL_COLOR,
            "food": FOOD_COLOR, "food_est": FOOD_EST_COLOR, "cog_est": COG_EST_COLOR,
            "cog": COG_COLOR, "orbit": ORBIT_COLOR, "obstacle": OBSTACLE_COLOR,
            "obstacle_edge": OBSTACLE_EDGE}


def save_figure(fig, path) -> None:
    """Save ``fig`` to ``path`` (format from the suffix) through a temporary file.

    A reader never sees a half-written figure.
    """
    path = Path(path)
    fmt = path.suffix[1:].lower() or "png"
    FigureCanvasAgg(fig)
    buf = io.BytesIO()
    # Fixed metadata: the same run gives the same bytes (no creation date).
    fig.savefig(buf, format=fmt, dpi=110, metadata=_NO_DATE.get(fmt))
    atomic_write(path, buf.getvalue())


def save_figures(fig, stem, formats=DEFAULT_FORMATS) -> list[Path]:
    """Save ``fig`` as ``stem.<fmt>`` for every format; returns the paths written."""
    stem = Path(stem)
    paths = []
    for fmt in formats:
        path = stem.with_name(f"{stem.name}.{fmt}")
        save_figure(fig, path)
        paths.append(path)
    return paths


def literal(text) -> str:
    """``text`` drawn as written: every ``$`` escaped, so that matplotlib never parses a
    user's string (a summary's name, a sweep's key or value) as mathtext, which fails
    the whole figure on a malformed formula (``$\\frac{a}{$``)."""
    return str(text).replace("$", r"\$")
