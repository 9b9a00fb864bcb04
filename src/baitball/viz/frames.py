"""Eight frames of a hunt in the manner of the paper's Fig. 3.

The moments are chosen from the run's own events: the start, the chase, the ring
closed, the first attack, the first kill, after the attack (the re-chase, or the ring
again), the late hunt and the end. Each frame shows the obstacles, filled, and the
food where it is at that frame, with its track over the whole run dashed when it moves.
"""

from __future__ import annotations

import numpy as np
from matplotlib.figure import Figure
from matplotlib.patches import Rectangle

from ..models.events import in_play
from ..metrics import RING_CLOSED_DEG, largest_gap_deg
from ..models.predators import S0, S1, S3
from .arena import food_moves, food_positions, obstacle_handle, obstacle_patches
from .style import (ESCAPE_COLOR, FOOD_COLOR, KILL_COLOR, PREY_COLOR, STATE_COLORS,
                    STATE_LABELS, save_figure, literal)


def event_frames(traj: dict) -> list[tuple[str, int]]:
    """The eight (label, frame index) pairs of a run, in time order.

    start: frame 0; ring closed: first frame with every predator in S1 and the largest
    angular gap between them, seen from the centre of the prey in play, at most
    ``metrics.RING_CLOSED_DEG`` (else the first with every predator in S1); chase: half
    way to it; first attack: first frame with a predator in S3; first kill: the frame of the
    earliest kill time; after the attack: the last frame of the first all-S0 spell
    after it (else the first frame after it with no predator in S3); late hunt: the frame of the last kill (half way from the re-chase to the
    end if it comes before); end: the last frame. A moment the run never reaches falls
    back to the one before it.
    """
    t, st = traj["t"], traj["pred_state"]
    T = len(t)
    last = T - 1

    def first(mask, default):
        idx = np.nonzero(mask)[0]
        return int(idx[0]) if idx.size else default

    encircling = (st == S1).all(axis=1)
    ring = first(encircling, last // 4)
    for i in np.flatnonzero(encircling):
        play = traj["prey_alive"][i] & ~traj["prey_escaped"][i]
        if play.any() and largest_gap_deg(traj["pred_pos"][i], traj["prey_pos"][i][play]
                                          .mean(axis=0)) <= RING_CLOSED_DEG:
            ring = int(i)
            break
    attack = first((st == S3).any(axis=1), ring)
    kills = np.sort(traj["kill_time"][np.isfinite(traj["kill_time"])])
    kill_idx = [int(np.searchsorted(t, k)) for k in kills]
    first_kill = kill_idx[0] if kill_idx else attack
    # After the attack: the last frame of the first all-S0 spell after the first kill,
    # when the school has scattered most and the ring has not yet re-formed; when the pod
    # encircles again without a chase, the first frame after that kill with no attacker.
    later = np.arange(T) > first_kill
    all_chase = (st == S0).all(axis=1) & later
    rechase = first(all_chase, first((st != S3).all(axis=1) & later, first_kill))
    if all_chase[rechase]:
        rechase = rechase + first(~all_chase[rechase:], T - rechase) - 1
    late = kill_idx[-1] if kill_idx and kill_idx[-1] > rechase else (rechase + last) // 2
    chase = max(1, ring // 2)
    picks = [("start", 0), ("chase", chase), ("ring closed", ring), ("first attack", attack),
             ("first kill", first_kill), ("after the attack", rechase),
             ("late hunt", late), ("end", last)]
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
