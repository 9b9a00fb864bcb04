"""The figures of one run: survival, predator states, estimation and tracking errors,
and the predators' state diagram (the paper's Fig. 1).

Each ``*_data`` function computes, from the trajectory alone, exactly the numbers its
``plot_*`` function draws, and every ``plot_*`` returns them, so tests can hold the
plotted data against ``summary.json`` and the trajectory rather than pixels.
:func:`write_figures` writes them all, with the eight event frames, into a folder.

Figures use :class:`matplotlib.figure.Figure` with the Agg canvas: no pyplot state, no
display.
"""

from __future__ import annotations

from pathlib import Path
from typing import Callable

import numpy as np
from matplotlib.figure import Figure
from matplotlib.lines import Line2D
from matplotlib.patches import Patch

from ..models.events import in_play
from ..models.predators import STATE_NAMES, TRANSITIONS
from .frames import frames_figure
from .style import (DEFAULT_FORMATS, ESCAPE_COLOR, KILL_COLOR, PREY_COLOR, STATE_COLORS,
                    STATE_LABELS, COG_EST_COLOR, FOOD_EST_COLOR, literal,
                    save_figures)

__all__ = ["survival_data", "plot_survival", "state_segments", "plot_states",
           "estimation_data", "plot_estimation", "tracking_data", "plot_tracking_error",
           "plot_state_diagram", "write_figures", "FIGURES"]

#: Stems of the files :func:`write_figures` writes, in order.
FIGURES = ("frames", "survival", "states", "estimation", "tracking_error", "state_diagram")


def _title(fig, title):
    if title:
        fig.suptitle(literal(title))


# -- survival ---------------------------------------------------------------------------

def survival_data(traj: dict) -> dict:
    """Prey alive (neither killed nor escaped), killed and escaped at every frame.

    The three counts add up to ``N`` at every frame; their last values are the
    ``alive``, ``killed`` and ``escaped`` of ``summary.json``.
    """
    alive, escaped = traj["prey_alive"], traj["prey_escaped"]
    return {"t": traj["t"], "alive": in_play(alive, escaped).sum(axis=1),
            "killed": (~alive).sum(axis=1), "escaped": (alive & escaped).sum(axis=1)}


def plot_survival(traj: dict, stem, formats=DEFAULT_FORMATS, title=None) -> dict:
    """Survival curve: prey alive, killed and escaped against time."""
    d = survival_data(traj)
    fig = Figure(figsize=(7.0, 3.6), layout="constrained")
    ax = fig.subplots()
    for key, color in (("alive", PREY_COLOR), ("killed", KILL_COLOR),
                       ("escaped", ESCAPE_COLOR)):
        ax.step(d["t"], d[key], where="post", color=color, lw=1.8,
                label=f"{key} ({int(d[key][-1])})")
    n = traj["prey_alive"].shape[1]
    ax.set_ylim(-0.5, n + 0.5)
    ax.set_xlim(d["t"][0], d["t"][-1])
    ax.set_xlabel("t [s]")
    ax.set_ylabel("prey")
    ax.grid(True, alpha=0.3)
    ax.legend(loc="center right")
    _title(fig, title or "survival")
    save_figures(fig, stem, formats)
    return d


# -- predator states --------------------------------------------------------------------

def state_segments(traj: dict) -> dict:
    """Runs of constant state per predator.

    The state recorded at frame ``i + 1`` is the one that drove the step from
    ``t_i`` to ``t_{i+1}``, so that interval is drawn in it; summed per state, the
    lengths are ``summary.json``'s ``time_in_state``.

    Returns
    -------
    dict
        ``initial`` (P,) the states at ``t = 0``; ``segments``: one list per predator of
        ``(start, end, state)`` with consecutive equal states merged; ``kills``: one list
        per predator of the times of its kills.
    """
    t, st = traj["t"], traj["pred_state"]
    P = st.shape[1]
    segments = []
    for l in range(P):  # P rows of a figure; the runs themselves are found by numpy
        s = st[1:, l]
        if s.size == 0:
            segments.append([])
            continue
        cut = np.flatnonzero(np.diff(s)) + 1
        starts = np.concatenate([[0], cut])
        ends = np.concatenate([cut, [s.size]])
        segments.append([(float(t[a]), float(t[b]), int(s[a])) for a, b in zip(starts, ends)])
    kill_time = traj["kill_time"]
    killer = traj.get("killer", np.full(kill_time.shape, -1))
    kills = [sorted(float(v) for v in kill_time[(killer == l) & np.isfinite(kill_time)])
             for l in range(P)]
    return {"initial": st[0].astype(int), "segments": segments, "kills": kills}


def plot_states(traj: dict, stem, formats=DEFAULT_FORMATS, title=None) -> dict:
    """Predator state timeline: one row per predator coloured by state, kills marked."""
    d = state_segments(traj)
    P = len(d["segments"])
    fig = Figure(figsize=(8.0, 0.45 * P + 1.6), layout="constrained")
    ax = fig.subplots()
    for l, segs in enumerate(d["segments"]):
        if segs:
            ax.broken_barh([(a, b - a) for a, b, _ in segs], (l - 0.4, 0.8),
                           facecolors=[STATE_COLORS[s] for _, _, s in segs], lw=0)
        k = d["kills"][l]
        ax.plot(k, [l] * len(k), "x", color=KILL_COLOR, ms=7, mew=1.8)
    ax.set_yticks(range(P), [f"predator {l}" for l in range(P)])
    ax.set_ylim(P - 0.5, -0.5)
    ax.set_xlim(traj["t"][0], traj["t"][-1])
    ax.set_xlabel("t [s]")
    handles = [Patch(color=c, label=lab) for c, lab in zip(STATE_COLORS, STATE_LABELS)]
    handles.append(Line2D([], [], ls="none", marker="x", color=KILL_COLOR, label="kill"))
    fig.legend(handles=handles, loc="outside lower center", ncol=len(handles), fontsize=8)
    _title(fig, title or "predator states")
    save_figures(fig, stem, formats)
    return d


# -- estimation -------------------------------------------------------------------------

def estimation_data(traj: dict) -> dict:
    """Error over time of the prey's food estimate and the predators' ``x^g`` estimate.

    ``food``: mean ``||w_k - w_o||`` over living prey; ``cog``: mean ``||x^g_l - x^g||``
    over predators, ``x^g`` the centre of the active prey (NaN when none is left).
    """
    return {"t": traj["t"], "food": traj["food_est_error"], "cog": traj["cog_est_error"]}


def plot_estimation(traj: dict, stem, formats=DEFAULT_FORMATS, title=None) -> dict:
    """Estimation errors: food estimate (prey, diffusion ATC) and centre of gravity."""
    d = estimation_data(traj)
    fig = Figure(figsize=(7.0, 5.0), layout="constrained")
    ax_f, ax_g = fig.subplots(2, 1, sharex=True)
    ax_f.plot(d["t"], d["food"], color=FOOD_EST_COLOR)
    ax_f.set_ylabel(r"mean $\|w_k - w_o\|$ [m]")
    ax_f.set_title("food estimate (prey)", fontsize=10)
    ax_g.plot(d["t"], d["cog"], color=COG_EST_COLOR)
    ax_g.set_ylabel(r"mean $\|x^g_l - x^g\|$ [m]")
    ax_g.set_title("centre of gravity estimate (predators)", fontsize=10)
    ax_g.set_xlabel("t [s]")
    for ax in (ax_f, ax_g):
        ax.set_ylim(bottom=0)
        ax.grid(True, alpha=0.3)
    ax_g.set_xlim(d["t"][0], d["t"][-1])
    _title(fig, title or "estimation error")
    save_figures(fig, stem, formats)
    return d


# -- tracking ---------------------------------------------------------------------------

def _rms_over(err, moving):
    n = moving.sum(axis=1)
    sq = np.where(moving, err * err, 0.0).sum(axis=1)
    return np.where(n > 0, np.sqrt(sq / np.maximum(n, 1)), np.nan), n


def tracking_data(traj: dict) -> dict:
    """RMS tracking error per navigation step over the agents that moved in it.

    Frame ``i + 1`` holds each agent's RMS error over the sub-steps from ``t_i`` to
    ``t_{i+1}``; prey move while alive at ``t_i``, predators always. ``*_n`` are those
    counts, so ``sqrt(sum(n rms^2) / sum(n))`` is the run's RMS of ``summary.json``.
    """
    t = traj["t"]
    alive = traj["prey_alive"][:-1]
    P = traj["pred_pos"].shape[1]
    pred_moving = np.ones((len(t) - 1, P), dtype=bool)
    out = {"t": t[1:]}
    for group, moving in (("prey", alive), ("pred", pred_moving)):
        for kind, key in (("position", "track_err"), ("heading", "head_err")):
            rms, n = _rms_over(traj[f"{group}_{key}"][1:], moving)
            out[f"{group}_{kind}"] = rms
        out[f"{group}_n"] = n
    return out


def plot_tracking_error(traj: dict, stem, formats=DEFAULT_FORMATS, title=None) -> dict:
    """Tracking error of the unicycles (position and heading), prey and predators."""
    d = tracking_data(traj)
    fig = Figure(figsize=(7.0, 5.0), layout="constrained")
    ax_p, ax_h = fig.subplots(2, 1, sharex=True)
    for group, label, color in (("prey", "prey", PREY_COLOR),
                                ("pred", "predators", STATE_COLORS[0])):
        ax_p.plot(d["t"], d[f"{group}_position"], color=color, lw=1.0, label=label)
        ax_h.plot(d["t"], d[f"{group}_heading"], color=color, lw=1.0, label=label)
    ax_p.set_ylabel("position RMS [m]")
    ax_h.set_ylabel("heading RMS [rad]")
    ax_h.set_xlabel("t [s]")
    for ax in (ax_p, ax_h):
        ax.set_ylim(bottom=0)
        ax.grid(True, alpha=0.3)
        ax.legend(loc="upper right")
    if len(d["t"]):
        ax_h.set_xlim(traj["t"][0], traj["t"][-1])
    _title(fig, title or "tracking error (per step, over moving agents)")
    save_figures(fig, stem, formats)
    return d


# -- all of them ------------------------------------------------------------------------

# -- the state diagram -------------------------------------------------------------------

#: Where each state sits in the diagram (on a 1.5 x 1 canvas): the hunt left to right,
#: the trap above, home below, no three in a line.
_NODE_XY = {0: (0.15, 0.55), 1: (0.62, 0.62), 2: (1.0, 0.92), 3: (1.32, 0.45),
            4: (0.7, 0.1)}


def plot_state_diagram(stem, formats=DEFAULT_FORMATS, title=None) -> list:
    """The predators' state machine, drawn from ``models.predators.TRANSITIONS`` (the
    table the rules run): a node per state, an arrow per edge with its guard. Returns
    the edges drawn, ``(from, to, guard)`` by state name."""
    fig = Figure(figsize=(10.5, 7.0))
    ax = fig.add_axes((0, 0, 1, 0.93))
    ax.set_axis_off()
    ax.set_xlim(0, 1.5)
    ax.set_ylim(0, 1)
    ax.set_aspect("equal")
    for k, (x, y) in _NODE_XY.items():
        ax.text(x, y, STATE_LABELS[k].replace(" ", "\n", 1), ha="center", va="center",
                fontsize=10, zorder=3,
                bbox=dict(boxstyle="circle,pad=0.6", fc=STATE_COLORS[k], ec="black",
                          alpha=0.85))
    pairs = {(a, b) for a, b, _ in TRANSITIONS}
    drawn = []
    for a, b, guard in TRANSITIONS:
        (xa, ya), (xb, yb) = _NODE_XY[a], _NODE_XY[b]
        rad = 0.3 if (b, a) in pairs else 0.12   # two ways: bend apart
        ax.annotate("", xy=(xb, yb), xytext=(xa, ya), zorder=2,
                    arrowprops=dict(arrowstyle="-|>", lw=1.2, shrinkA=32, shrinkB=32,
                                    connectionstyle=f"arc3,rad={rad}"))
        # the guard at the curve's middle: matplotlib's arc3 puts its control point at
        # mid + rad (dy, -dx), and the curve passes half way to it
        dx, dy = xb - xa, yb - ya
        ax.text((xa + xb) / 2 + 0.5 * rad * dy, (ya + yb) / 2 - 0.5 * rad * dx, guard,
                ha="center", va="center", fontsize=7.5, zorder=4,
                bbox=dict(boxstyle="round,pad=0.15", fc="white", ec="none", alpha=0.85))
        drawn.append((STATE_NAMES[a], STATE_NAMES[b], guard))
    fig.suptitle(title or "predator states and transitions (Table I, MODEL.md §5.5)")
    save_figures(fig, stem, formats)
    return drawn


def write_figures(traj: dict, summary: dict, out_dir, formats=DEFAULT_FORMATS,
                  progress: Callable[[float], None] | None = None, obstacles=()) -> dict:
    """Write every figure of a run into ``out_dir`` (created if needed).

    Parameters
    ----------
    traj : dict
        The trajectory arrays (keys of :mod:`baitball.recorder`).
    summary : dict
        The run's ``summary.json``: its ``mode``, ``seed`` and ``controller`` name the
        figures; tracking errors are drawn in unicycle mode only.
    out_dir : path
        Folder of the figures, ``<stem>.<format>`` each, made if missing (in a directory
        that exists).
    formats : sequence of str
        Any of ``png``, ``svg``, ``pdf``.
    progress : callable, optional
        Called with the fraction done after each figure.
    obstacles : sequence of CircleObstacle or PolygonObstacle
        The world's obstacles (:func:`baitball.world.obstacles` of the run's
        configuration), drawn in the figures of the arena (the frames).

    Returns
    -------
    dict
        Stem to ``{"paths": [...], "data": ...}``, the data as returned by each plot.
    """
    out = Path(out_dir)
    out.mkdir(exist_ok=True)  # in a directory that exists: a lost one is not made again
    tag = f"seed {summary.get('seed', '?')}: {summary.get('mode', '?')}, " \
          f"{summary.get('controller', '?')}"
    jobs = [("frames", lambda stem: _frames(traj, stem, formats, tag, obstacles)),
            ("survival", lambda stem: plot_survival(traj, stem, formats, f"survival ({tag})")),
            ("states", lambda stem: plot_states(traj, stem, formats,
                                                f"predator states ({tag})")),
            ("estimation", lambda stem: plot_estimation(traj, stem, formats,
                                                        f"estimation error ({tag})"))]
    if summary.get("mode") == "unicycle" and "prey_track_err" in traj:
        jobs.append(("tracking_error", lambda stem: plot_tracking_error(
            traj, stem, formats, f"tracking error ({tag})")))
    jobs.append(("state_diagram", lambda stem: plot_state_diagram(stem, formats)))
    result = {}
    for n, (name, job) in enumerate(jobs, start=1):
        data = job(out / name)
        result[name] = {"paths": [out / f"{name}.{f}" for f in formats], "data": data}
        if progress is not None:
            progress(n / len(jobs))
    return result


def _frames(traj, stem, formats, title, obstacles):
    fig, picks = frames_figure(traj, title, obstacles)
    save_figures(fig, stem, formats)
    return picks
