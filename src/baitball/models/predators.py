"""Predator behaviour: cooperative hunting by a state machine (paper Sec. III, Table I).

MODEL.md §5. States per predator: S0 chase, S1 encircle, S2 trap, S3 attack and RETURN.
All functions work on arrays with a leading batch axis ``(B, P, ...)``; the group
coordination (who traps which outlier, whose turn it is to attack) is vectorised over
the batch with no loop over predators.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from ..geometry import cross, norm, perp, saturate_unit, unit, clip_norm

S0, S1, S2, S3, RETURN = 0, 1, 2, 3, 4
STATE_NAMES = ("S0", "S1", "S2", "S3", "RETURN")


class Transition(NamedTuple):
    """Result of :func:`transition`."""

    mode: np.ndarray      # (B, P) int8, new state
    entered: np.ndarray   # (B, P) bool, state changed this step
    c2: np.ndarray        # (B, P) float, encircle direction (+1 counter-clockwise)
    trap: np.ndarray      # (B, P) int, outlier trapped in S2, else -1
    rr: np.ndarray        # (B,) int, round-robin pointer of the next attacker
    new_attack: np.ndarray  # (B, P) bool, started an attack this step


def encircle_direction(xp: np.ndarray, xg: np.ndarray, tie: np.ndarray) -> np.ndarray:
    """``c2`` of Table I: +1 (counter-clockwise) if the right-hand semicircle holds fewer
    predators, facing ``x^g``; -1 if the left does; ``tie`` (+-1) otherwise.

    Moving counter-clockwise about ``x^g`` heads to the predator's right, so each
    predator moves toward its emptier side and the ring spreads.
    """
    facing = xg - xp                                     # (B, P, 2)
    rel = xp[:, None, :, :] - xp[:, :, None, :]          # (B, l, j, 2): x_j - x_l
    side = cross(facing[:, :, None, :], rel)             # > 0: j on l's left
    left = (side > 0).sum(axis=-1)
    right = (side < 0).sum(axis=-1)
    return np.where(right < left, 1.0, np.where(left < right, -1.0, tie))


def transition(mode, t_entered, t, p, dist_g, prey_g, prey_d, trap_target, target_gone,
               c2, tie, rr, visible_any, attacker_done, xp, xg) -> Transition:
    """One step of the state machine (MODEL.md §5.5).

    Parameters
    ----------
    mode, t_entered : (B, P) current state and the time it was entered.
    t : (B,) time now.
    p : predator parameters (``r1, r2, r_g, r_lost, ring_tol, t_dwell``).
    dist_g : (B, P) ``||x^g - x^p||``.
    prey_g, prey_d : (B, P, N) measured distance of prey ``n`` from predator ``l``'s
        ``x^g_l`` and from ``x^p_l``; ``inf`` where ``l`` does not see ``n``.
    trap_target : (B, P) outlier trapped in S2, -1 if none.
    target_gone : (B, P) bool, the predator's target was killed or escaped.
    c2 : (B, P) encircle directions; ``tie`` (B, P) random +-1 for ties.
    rr : (B,) round-robin pointer of the next attacker.
    visible_any : (B,) bool, some prey is still visible to the group.
    attacker_done : (B,) bool, the running attack ends now (kill, escape or timeout).
    xp, xg : (B, P, 2) predator positions and centre-of-gravity estimates.
    """
    B, P = mode.shape
    N = prey_g.shape[-1]
    rows = np.arange(B)
    old = mode
    dwell = (t[:, None] - t_entered) >= p.t_dwell - 1e-9
    trap = trap_target
    trapped_g = np.take_along_axis(prey_g, np.maximum(trap, 0)[..., None], axis=2)[..., 0]

    # S3 -> S0: the whole group re-chases at once, overriding the dwell time
    new = np.where(attacker_done[:, None] & (old != RETURN), S0, old)
    # S2 -> S1: outlier back in the school, killed or escaped
    back = (new == S2) & (target_gone | (dwell & (trapped_g <= p.r_g)))
    new = np.where(back, S1, new)
    # a state entered this step has not dwelt: one transition per predator and step
    dwell = dwell & (new == old)
    # S0 -> S1 at the encircle distance
    new = np.where((new == S0) & dwell & (dist_g <= p.r1), S1, new)
    dwell = dwell & (new == old)
    # any -> S0 when the school is lost
    new = np.where((new != RETURN) & (new != S0) & dwell & (dist_g > p.r_lost), S0, new)
    dwell = dwell & (new == old)

    # S1 -> S2: the farthest outlier not yet trapped goes to its nearest free predator
    free = (new == S1) & dwell
    taken = np.zeros((B, N + 1), dtype=bool)
    np.put_along_axis(taken, np.where(new == S2, trap, N), True, axis=1)
    near = (prey_g > p.r_g) & (prey_d <= 1.5 * p.r2) & free[..., None] & ~taken[:, None, :N]
    score = np.where(near, prey_g, -np.inf).max(axis=1)                  # (B, N)
    prey_star = np.argmax(score, axis=1)
    has_trap = np.isfinite(score[rows, prey_star])
    d_star = np.where(near[rows, :, prey_star], prey_d[rows, :, prey_star], np.inf)
    trapper = np.argmin(d_star, axis=1)
    start_trap = np.zeros((B, P), dtype=bool)
    start_trap[rows, trapper] = has_trap
    new = np.where(start_trap, S2, new)
    trap = np.where(start_trap, prey_star[:, None], trap)

    # S1 -> S3 by turns: nobody traps or attacks, every predator on a closed ring
    ring = np.abs(dist_g - p.r2) <= p.ring_tol
    turn = rr % P
    go = ((new == S1) & ring).all(axis=1) & dwell[rows, turn] & visible_any
    new_attack = np.zeros((B, P), dtype=bool)
    new_attack[rows, turn] = go
    new = np.where(new_attack, S3, new)

    # all -> RETURN when no prey is visible
    new = np.where(visible_any[:, None], new, RETURN).astype(np.int8)
    entered = new != old
    c2 = np.where(entered & (new == S1), encircle_direction(xp, xg, tie), c2)
    trap = np.where(new == S2, trap, -1)
    return Transition(new, entered, c2, trap, rr + go, new_attack)


def desired_direction(mode, xp, xg, w, v_w, c2, home, p, dt) -> np.ndarray:
    """Desired velocity ``v^d`` of each state (paper Table I, MODEL.md §5.4).

    Parameters
    ----------
    mode : (B, P) states; xp, xg, w, v_w, home : (B, P, 2) position, ``x^g``, node of
        interest ``w``, its velocity ``v_w`` and home; c2 : (B, P) encircle direction.
    """
    # S0 chase
    chase = unit(xg - xp)
    # S1 encircle, with the radial term that holds the orbit in discrete time
    out = xp - xg
    r = norm(out)
    circle = unit(c2[..., None] * unit(perp(out)) + (p.k_rad * (p.r2 - r))[..., None] * unit(out))
    # S2 trap: approach, back off, or circle the outlier the short way round to its side
    # away from x^g (MODEL.md DECISION: the printed sign of c3 pushes it out)
    z = w - xp
    dz = norm(z)[..., None]
    side = cross(xp - w, w - xg)  # = (w - x^g)^T (x^p - w)^perp of Table I
    c3 = (np.where(side > 0, 1.0, -1.0) if p.c3_rule == "printed"
          else np.where(side > 0, -1.0, 1.0))[..., None]
    trap = np.where(dz > 1.5 * p.r3, unit(z), np.where(dz < p.r3, -unit(z), c3 * unit(perp(z))))
    # S3 attack: intercept
    attack = unit(w + dt * v_w - xp)
    # RETURN: saturated approach, so the predator stops at home
    back = saturate_unit(home - xp)
    m = mode[..., None]
    return np.where(m == S0, chase, np.where(m == S1, circle, np.where(
        m == S2, trap, np.where(m == S3, attack, back))))


def velocity(v_d, delta, sep, returning, p) -> np.ndarray:
    """Predator velocity, paper eq. 1 with separation (MODEL.md §5.1).

    ``v^p = lambda^p v^d + gamma^p delta^p + gamma_sep s^p``, ``||v^p|| <= v_max``.
    Predators going home drop the spacing spring (homes are closer than ``r_p``, so it
    would hold them off home) but keep separation.
    """
    spring = np.where(returning[..., None], 0.0, p.gamma * delta)
    return clip_norm(p.lambda_ * v_d + spring + p.gamma_sep * sep, p.v_max)
