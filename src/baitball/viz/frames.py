"""Eight frames of a hunt in the manner of the paper's Fig. 3.

The moments are the story's beats, found in the run's own states and events: the chase,
the ring, the first attack, the break-out, the chase again, the ring again, the last
kill and the end, the survivors at the food. Each frame shows the obstacles, filled, and the
food where it is at that frame, with its track over the whole run dashed when it moves.
"""

from __future__ import annotations

import numpy as np
from matplotlib.figure import Figure
from matplotlib.patches import Rectangle

from ..models.events import in_play
from ..metrics import RING_CLOSED_DEG, largest_gap_deg
from ..models.predators import S0, S1, S2, S3
from .arena import food_moves, food_positions, obstacle_handle, obstacle_patches
from .style import (ESCAPE_COLOR, FOOD_COLOR, KILL_COLOR, PREY_COLOR, STATE_COLORS,
                    STATE_LABELS, save_figure, literal)


def event_frames(traj: dict) -> list[tuple[str, int]]:
    """The eight (label, frame index) pairs of a run, the story's beats in time order
    (the paper's Fig. 3: chase, ring, attack, break-out, chase again, ring again, the
    last kill, the survivors back at the food).

    ring: the first frame with every predator in S1 and the largest angular gap between
    them, seen from the centre of the prey in play, at most ``metrics.RING_CLOSED_DEG``
    (else the first with every predator in S1); chase: half way to it, the pod on its
    way across the school's; first attack: the first frame with a predator in S3;
    break-out: the last frame of that attack; chase again: the first frame after it with
    the whole pod in S0 (its middle frame when the spell is long); ring again: the first
    closed ring after that, as the ring (else the first frame with every predator in S1
    or S2); last kill: the frame of the latest
    kill; end: the last frame, the survivors at the food. A beat the run never reaches
    falls back to the one before it.
    """
    t, st = traj["t"], traj["pred_state"]
    T = len(t)
    last = T - 1
    idx = np.arange(T)

    def first(mask, default):
        hits = np.nonzero(mask)[0]
        return int(hits[0]) if hits.size else default

    encircling = (st == S1).all(axis=1)

    def closed(after, default):  # the first closed ring after frame `after`
        for i in np.flatnonzero(encircling & (idx > after)):
            play = traj["prey_alive"][i] & ~traj["prey_escaped"][i]
            if play.any() and largest_gap_deg(traj["pred_pos"][i], traj["prey_pos"][i][play]
                                              .mean(axis=0)) <= RING_CLOSED_DEG:
                return int(i)
        return default

    ring = closed(-1, first(encircling, last // 4))
    attacking = (st == S3).any(axis=1)
    attack = first(attacking, ring)
    breakout = first(~attacking & (idx > attack), attack + 1) - 1
    chasing = (st == S0).all(axis=1) & (idx > breakout)
    rechase = first(chasing, breakout)
    if chasing[rechase]:  # the middle of the spell, the pod on its way again
        rechase += first(~chasing[rechase:], T - rechase) // 2
    again = closed(rechase, first(((st == S1) | (st == S2)).all(axis=1) & (idx > rechase),
                                  rechase))
    kills = traj["kill_time"][np.isfinite(traj["kill_time"])]
    kill = int(np.searchsorted(t, kills.max())) if kills.size else again
    picks = [("chase", max(1, ring // 2)), ("ring", ring), ("first attack", attack),
             ("break-out", breakout), ("chase again", rechase), ("ring again", again),
             ("last kill", max(kill, again)), ("end", last)]
    return [(label, int(min(max(i, 0), last))) for label, i in picks]


def draw_frame(ax, traj: dict, i: int, trail: float = 3.0, obstacles=()) -> None:
    """Draw frame ``i``: the obstacles, the food (and its track when it moves), trails,
    prey, predators coloured by state, kills and escapes.

    Parameters
    ----------
    ax : matplotlib.axes.Axes
        Where to draw.
    traj : dict
        Trajectory arrays (keys of :mod:`baitball.recorder`).
    i : int
        Frame index.
    trail : float
        Length of the trails [s].
    obstacles : sequence of CircleObstacle or PolygonObstacle
        The world's obstacles (:func:`baitball.world.obstacles`).
    """
    t = traj["t"]
    arena = float(np.ravel(traj["arena"])[0])
    dt = t[1] - t[0] if len(t) > 1 else 0.1
    j0 = max(0, i - int(round(trail / dt)))
    ax.add_patch(Rectangle((-arena, -arena), 2 * arena, 2 * arena, fill=False, lw=0.8,
                           ls="--", ec="0.5"))
    for patch in obstacle_patches(obstacles):
        ax.add_patch(patch)
    food = food_positions(traj)
    if food_moves(traj):
        ax.plot(food[:, 0], food[:, 1], ls="--", lw=0.7, color=FOOD_COLOR)
    ax.plot(*food[i], marker="*", ms=12, color=FOOD_COLOR, ls="none")
    alive, esc = traj["prey_alive"][i], traj["prey_escaped"][i]
    xs = traj["prey_pos"]
    for k in range(xs.shape[1]):
        if alive[k]:
            ax.plot(xs[j0:i + 1, k, 0], xs[j0:i + 1, k, 1], lw=0.6, color=PREY_COLOR, alpha=0.5)
    live = in_play(alive, esc)
    ax.plot(xs[i, live, 0], xs[i, live, 1], "o", ms=3.5, color=PREY_COLOR)
    ax.plot(xs[i, alive & esc, 0], xs[i, alive & esc, 1], "o", ms=3.5, mfc="none",
            color=ESCAPE_COLOR)
    dead = ~alive
    ax.plot(xs[i, dead, 0], xs[i, dead, 1], "x", ms=5, color=KILL_COLOR)
    xp, sp = traj["pred_pos"], traj["pred_state"][i]
    for l in range(xp.shape[1]):
        c = STATE_COLORS[int(sp[l])]
        ax.plot(xp[j0:i + 1, l, 0], xp[j0:i + 1, l, 1], lw=0.8, color=c, alpha=0.6)
        ax.plot(xp[i, l, 0], xp[i, l, 1], "^", ms=6, color=c)
    ax.set_xlim(-arena - 1.5, arena + 1.5)
    ax.set_ylim(-arena - 1.5, arena + 1.5)
    ax.set_aspect("equal")
    ax.tick_params(labelsize=6)


def plot_frames(traj: dict, path, title: str | None = None,
                obstacles=()) -> list[tuple[str, int]]:
    """Write the eight event frames of a run to ``path``; returns the chosen frames."""
    fig, picks = frames_figure(traj, title, obstacles)
    save_figure(fig, path)
    return picks


def frames_figure(traj: dict, title: str | None = None, obstacles=()):
    """The figure of the eight event frames and the ``(label, frame)`` pairs it shows.

    Parameters
    ----------
    traj : dict
        Trajectory arrays.
    title : str, optional
        Figure title.
    obstacles : sequence of CircleObstacle or PolygonObstacle
        The world's obstacles, drawn in every frame.
    """
    picks = event_frames(traj)
    fig = Figure(figsize=(13, 7), constrained_layout=True)
    axes = fig.subplots(2, 4)
    alive, esc = traj["prey_alive"], traj["prey_escaped"]
    for n, (ax, (label, i)) in enumerate(zip(axes.ravel(), picks), start=1):
        draw_frame(ax, traj, i, obstacles=obstacles)
        killed = int((~alive[i]).sum())
        escaped = int(esc[i].sum())
        ax.set_title(f"frame {n}: {label}\nt = {traj['t'][i]:.1f} s, killed {killed}, "
                     f"escaped {escaped}", fontsize=8)
    handles = [axes[0, 0].plot([], [], "^", color=STATE_COLORS[s], label=STATE_LABELS[s])[0]
               for s in range(len(STATE_LABELS))]
    handles += [axes[0, 0].plot([], [], "o", color=PREY_COLOR, label="prey")[0],
                axes[0, 0].plot([], [], "o", mfc="none", color=ESCAPE_COLOR, label="escaped")[0],
                axes[0, 0].plot([], [], "x", color=KILL_COLOR, label="killed")[0],
                axes[0, 0].plot([], [], "*", color=FOOD_COLOR, label="food")[0]]
    if food_moves(traj):
        handles.append(axes[0, 0].plot([], [], ls="--", lw=0.7, color=FOOD_COLOR,
                                       label="food track")[0])
    if len(obstacles):
        handles.append(obstacle_handle())
    fig.legend(handles=handles, loc="outside lower center", ncol=len(handles), fontsize=8)
    if title:
        fig.suptitle(literal(title))
    return fig, picks
