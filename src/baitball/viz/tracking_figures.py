"""Figures of the single-UAV tracking case (paper Fig. 2).

Uses :class:`matplotlib.figure.Figure` with the Agg canvas directly, so no
pyplot global state is touched and no display is needed. Files are written
atomically: to a temporary file in the target directory, then renamed.
"""

from __future__ import annotations

import os

from matplotlib.figure import Figure

from .style import save_figure

__all__ = ["plot_tracking", "plot_tracking_comparison"]

_ERRORS = (("x_e", r"$x_e$"), ("y_e", r"$y_e$"), ("theta_e", r"$\theta_e$"))


def _drawn(ax_e, ax_p) -> dict:
    """What the two panels show, read back from their lines (for tests)."""
    out = {}
    for line, (key, _) in zip(ax_e.get_lines(), _ERRORS):
        out[key] = (line.get_xdata(), line.get_ydata())
    path, ref = ax_p.get_lines()[:2]
    out["path"] = (path.get_xdata(), path.get_ydata())
    out["reference"] = (ref.get_xdata(), ref.get_ydata())
    return out


def _save(fig, path):
    for p in ([path] if isinstance(path, (str, os.PathLike)) else path):
        save_figure(fig, p)


def _errors_panel(ax, data, title=None):
    for key, label in _ERRORS:
        ax.plot(data["t"], data[key], label=label)
    ax.axhline(0.0, color="0.6", lw=0.8)
    ax.set_xlabel("t [s]")
    ax.set_ylabel("error")
    ax.legend(loc="upper right")
    ax.grid(True, alpha=0.3)
    if title:
        ax.set_title(title)


def _path_panel(ax, data, title=None):
    ax.plot(data["x"], data["y"], color="C0", lw=2.0, label="UAV")
    # Drawn over the path: once converged the two coincide.
    ax.plot(data["x_r"], data["y_r"], "--", color="k", lw=1.0, label="reference")
    ax.plot(data["x"][0], data["y"][0], "o", color="C0", ms=4)
    ax.plot(data["x_r"][0], data["y_r"][0], "s", color="0.3", ms=4)
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_aspect("equal", adjustable="datalim")
    ax.legend(loc="best")
    ax.grid(True, alpha=0.3)
    if title:
        ax.set_title(title)


def plot_tracking(data, path, title=None):
    """Write the two panels of paper Fig. 2 for one run.

    Parameters
    ----------
    data : dict
        Output of :func:`baitball.tracking_case.simulate_tracking`.
    path : str or os.PathLike, or a list of them
        Output file(s); the format follows the extension (PNG if none).
    title : str, optional
        Figure title.

    Returns
    -------
    dict
        The drawn data: ``x_e``, ``y_e``, ``theta_e``, ``path``, ``reference`` as
        ``(x, y)`` arrays read back from the figure's lines.

    Notes
    -----
    Left: errors ``x_e``, ``y_e``, ``theta_e`` against ``t`` (Fig. 2a).
    Right: vehicle path ``(x, y)`` against the reference ``(x_r, y_r)``
    (Fig. 2b).
    """
    fig = Figure(figsize=(10.0, 4.2), layout="constrained")
    ax_e, ax_p = fig.subplots(1, 2)
    _errors_panel(ax_e, data, "state error convergence")
    _path_panel(ax_p, data, "reference tracking")
    if title:
        fig.suptitle(title)
    _save(fig, path)
    return _drawn(ax_e, ax_p)


def plot_tracking_comparison(datasets, path, title=None):
    """Write Fig. 2's panels for several controllers side by side.

    Parameters
    ----------
    datasets : dict of str to dict
        Controller name to :func:`baitball.tracking_case.simulate_tracking` output.
    path : str or os.PathLike, or a list of them
        Output file(s); the format follows the extension (PNG if none).
    title : str, optional
        Figure title.

    Returns
    -------
    dict of str to dict
        Controller name to its drawn data, as returned by :func:`plot_tracking`.

    Notes
    -----
    One column per controller, in the order given: errors on top, path below.
    """
    if not datasets:
        raise ValueError("no datasets to plot")
    n = len(datasets)
    fig = Figure(figsize=(4.2 * n, 7.6), layout="constrained")
    axes = fig.subplots(2, n, squeeze=False)
    drawn = {}
    for j, (name, data) in enumerate(datasets.items()):
        _errors_panel(axes[0, j], data, name)
        _path_panel(axes[1, j], data)
        drawn[name] = _drawn(axes[0, j], axes[1, j])
    if title:
        fig.suptitle(title)
    _save(fig, path)
    return drawn
