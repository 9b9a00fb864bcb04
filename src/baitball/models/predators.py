"""Predator behaviour: cooperative hunting by a state machine (paper Sec. III, Table I).

MODEL.md §5. States per predator: ``S0`` chase, ``S1`` encircle, ``S2`` trap, ``S3``
attack and ``RETURN``. Each function is one rule of one episode's pod; what a predator
sees comes as lists by predator (``vptr``; ``vn`` the prey, ascending, ``vg``/``vd``
their measured distances from ``x^g_l`` and from ``x^p_l``).
"""

from __future__ import annotations

import numpy as np
from numba import njit

from .vec import TINY, clip, norm, saturate_unit, unit

S0, S1, S2, S3, RETURN = 0, 1, 2, 3, 4
STATE_NAMES = ("S0", "S1", "S2", "S3", "RETURN")
#: Trap circling sides, in the order of the schema's ``predators.c3_rule``.
C3_AWAY, C3_PRINTED = 0, 1


@njit(cache=True)
def attack_over(mode, kills, target_gone, t, t_entered, t_attack):
    """The running attack ends (MODEL.md §5.5): its predator killed, its target was
    killed or escaped, or it has lasted ``t_attack``."""
    return mode == S3 and (kills > 0 or target_gone or t - t_entered >= t_attack - TINY)


@njit(cache=True)
def transition(old, dwelt, trap_gone, trapped_g, attack_done, dist_g, r_g, r1, r_lost):
    """The guarded transitions of one predator (MODEL.md §5.5), one per step at most.

    Parameters
    ----------
    old : int
        State at the start of the step.
    dwelt : bool
        It has been in ``old`` for ``t_dwell``.
    trap_gone : bool
        Its trapped outlier was killed or escaped.
    trapped_g : float
        Measured distance of the trapped outlier from ``x^g`` (inf if unseen).
    attack_done : bool
        The pod's running attack ends now.
    dist_g : float
        ``||x^g_l - x^p_l||``.
    r_g, r1, r_lost : float
        Outlier distance, encircle distance and the distance the school is lost at.

    Returns
    -------
    new : int
    dwelt : bool
        Still dwelt (False once a transition fired: a state entered has not dwelt).
    """
    # S3 -> S0: the whole pod re-chases at once, overriding the dwell time
    new = S0 if (attack_done and old != RETURN) else old
    # S2 -> S1: outlier back in the school, killed or escaped
    if new == S2 and (trap_gone or (dwelt and trapped_g <= r_g)):
        new = S1
    dwelt = dwelt and new == old
    # S0 -> S1 at the encircle distance
    if new == S0 and dwelt and dist_g <= r1:
        new = S1
    dwelt = dwelt and new == old
    # any -> S0 when the school is lost
    if new != RETURN and new != S0 and dwelt and dist_g > r_lost:
        new = S0
    return new, dwelt and new == old


@njit(cache=True)
def _find(a, lo, hi, v):
    # position of v in the ascending a[lo:hi], -1 if absent (a bisection written out:
    # numba's searchsorted costs a quarter second of compile time)
    end = hi
    while lo < hi:
        mid = (lo + hi) // 2
        if a[mid] < v:
            lo = mid + 1
        else:
            hi = mid
    return lo if lo < end and a[lo] == v else -1


@njit(cache=True)
def trapped_distance(p, trap, vptr, vn, vg):
    """Measured distance from ``x^g_p`` of the outlier ``trap`` (inf if ``p`` does not
    see it)."""
    j = _find(vn, vptr[p], vptr[p + 1], max(trap, 0))
    return vg[j] if j >= 0 else np.inf


@njit(cache=True)
def select_trap(new, dwelt, trap, vptr, vn, vg, vd, N, r_g, r2):
    """S1 -> S2 (MODEL.md §5.5): the farthest outlier from ``x^g`` (beyond ``r_g``, within
    ``1.5 r2`` of a free encircling predator, not yet trapped) goes to its nearest free
    predator. Updates ``new`` and ``trap`` in place."""
    P = new.shape[0]
    taken = np.zeros(N + 1, dtype=np.bool_)
    for p in range(P):
        taken[trap[p] if new[p] == S2 else N] = True
    lim = 1.5 * r2
    score = np.full(N, -np.inf)
    for p in range(P):
        if new[p] == S1 and dwelt[p]:
            for j in range(vptr[p], vptr[p + 1]):
                n = vn[j]
                if vg[j] > r_g and vd[j] <= lim and not taken[n] and vg[j] > score[n]:
                    score[n] = vg[j]
    star = 0
    for n in range(N):
        if score[n] > score[star]:
            star = n
    if not np.isfinite(score[star]):
        return
    dbest = np.inf
    trapper = 0
    for p in range(P):
        if new[p] == S1 and dwelt[p]:
            j = _find(vn, vptr[p], vptr[p + 1], star)
            if j >= 0 and vg[j] > r_g and vd[j] <= lim and vd[j] < dbest:
                dbest = vd[j]
                trapper = p
    new[trapper] = S2
    trap[trapper] = star


@njit(cache=True)
def attack_turn(new, dwelt, dist_g, rr, r2, ring_tol, visible_any):
    """S1 -> S3 by turns (MODEL.md §5.5): predator ``rr mod P`` attacks when nobody
    traps or attacks, every predator is on the closed ring (within ``ring_tol`` of the
    orbit ``r2``), it has dwelt, and some prey is visible. Returns whether it goes."""
    P = new.shape[0]
    turn = rr % P
    go = visible_any and dwelt[turn]
    for p in range(P):
        go = go and new[p] == S1 and abs(dist_g[p] - r2) <= ring_tol
    return go


@njit(cache=True)
def encircle_direction(p, xp, gx, gy, tie):
    """``c2`` of Table I: +1 (counter-clockwise) if the right-hand half-plane, facing
    ``x^g``, holds fewer predators, -1 if the left does, ``tie`` (+-1) otherwise.
    Moving counter-clockwise about ``x^g`` heads to the predator's right, so each moves
    toward its emptier side and the ring spreads."""
    fx, fy = gx - xp[p, 0], gy - xp[p, 1]
    left, right = 0, 0
    for j in range(xp.shape[0]):
        rx, ry = xp[j, 0] - xp[p, 0], xp[j, 1] - xp[p, 1]
        side = fx * ry - fy * rx
        if side > 0:
            left += 1
        elif side < 0:
            right += 1
    if right < left:
        return 1.0
    if left < right:
        return -1.0
    return tie


@njit(cache=True)
def select_target(mode, trap, q0, q1, vn, vg, vd):
    """The node of interest (MODEL.md §5.3) among the prey a predator sees
    (``vn[q0:q1]``): the trapped outlier in S2, the nearest prey in S3, else the prey
    farthest from ``x^g``. -1 when it sees none or is going home."""
    if q1 == q0 or mode == RETURN:
        return -1
    if mode == S2:
        return trap
    tgt = vn[q0]
    if mode == S3:
        best = np.inf
        for j in range(q0, q1):
            if vd[j] < best:
                best, tgt = vd[j], vn[j]
        return tgt
    best = -np.inf
    for j in range(q0, q1):
        if vg[j] > best:
            best, tgt = vg[j], vn[j]
    # numpy's argmax over all prey: an unseen prey of lower index ties at -inf
    return 0 if best == -np.inf else tgt


@njit(cache=True)
def chase(px, py, gx, gy):
    """S0 chase: ``v^d = u(x^g - x^p)`` (Table I)."""
    return unit(gx - px, gy - py)


@njit(cache=True)
def encircle(px, py, gx, gy, c2, r2, k_rad):
    """S1 encircle: ``v^d = u(c2 u((x^p - x^g)^perp) + k_rad (r2 - r) u(x^p - x^g))``,
    the orbit of radius ``r2`` about ``x^g`` with the radial term that holds it in
    discrete time (Table I, MODEL.md §5.4)."""
    ox, oy = px - gx, py - gy
    r = norm(ox, oy)
    a1x, a1y = unit(-oy, ox)
    a2x, a2y = unit(ox, oy)
    kr = k_rad * (r2 - r)
    return unit(c2 * a1x + kr * a2x, c2 * a1y + kr * a2y)


@njit(cache=True)
def trap_outlier(px, py, wx, wy, gx, gy, r3, c3_rule):
    """S2 trap (Table I): approach the outlier ``w`` beyond ``1.5 r3``, back off inside
    ``r3``, else circle it, ``v^d = c3 u((w - x^p)^perp)``.

    ``c3_rule``: ``C3_AWAY`` (MODEL.md DECISION) circles the short way round to the
    outlier's side away from ``x^g``; ``C3_PRINTED`` takes the sign printed in Table I,
    ``c3 = sign((w - x^g)^T (x^p - w)^perp)``, which pushes the outlier out.
    """
    zx, zy = wx - px, wy - py
    dz = norm(zx, zy)
    side = (px - wx) * (wy - gy) - (py - wy) * (wx - gx)
    if c3_rule == C3_PRINTED:
        c3 = 1.0 if side > 0 else -1.0
    else:
        c3 = -1.0 if side > 0 else 1.0
    if dz > 1.5 * r3:
        return unit(zx, zy)
    if dz < r3:
        ux, uy = unit(zx, zy)
        return -ux, -uy
    ux, uy = unit(-zy, zx)
    return c3 * ux, c3 * uy


@njit(cache=True)
def attack(px, py, wx, wy, vwx, vwy, dt):
    """S3 attack: intercept, ``v^d = u(w + dt v_w - x^p)``."""
    return unit(wx + dt * vwx - px, wy + dt * vwy - py)


@njit(cache=True)
def go_home(px, py, hx, hy):
    """RETURN: a saturated approach ``h(home - x^p)``, so the predator stops at home."""
    return saturate_unit(hx - px, hy - py)


@njit(cache=True)
def desired_direction(mode, px, py, gx, gy, wx, wy, vwx, vwy, hx, hy, c2, r2, k_rad, r3,
                      c3_rule, dt):
    """``v^d`` of the predator's state (Table I)."""
    if mode == S0:
        return chase(px, py, gx, gy)
    if mode == S1:
        return encircle(px, py, gx, gy, c2, r2, k_rad)
    if mode == S2:
        return trap_outlier(px, py, wx, wy, gx, gy, r3, c3_rule)
    if mode == S3:
        return attack(px, py, wx, wy, vwx, vwy, dt)
    return go_home(px, py, hx, hy)


@njit(cache=True)
def velocity(vdx, vdy, dx, dy, sx, sy, returning, lam, gamma, gamma_sep, v_max):
    """Predator velocity, paper eq. (1) with separation (MODEL.md §5.1):
    ``v^p = lambda^p v^d + gamma^p delta^p + gamma_sep s^p``, ``||v^p|| <= v_max``.
    Going home drops the spacing spring (homes are closer than ``r_p``) but keeps
    separation."""
    if returning:
        spx, spy = 0.0, 0.0
    else:
        spx, spy = gamma * dx, gamma * dy
    return clip(lam * vdx + spx + gamma_sep * sx, lam * vdy + spy + gamma_sep * sy, v_max)
