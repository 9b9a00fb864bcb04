"""Prey behaviour: a mobile adaptive network that forages, evades and self-organises.

MODEL.md §4, after Tu & Sayed (mobile adaptive networks) and El Ferik (multi-threat
evasion). Each function is one rule for one prey ``k`` of one episode; neighbours come
as lists (CSR ``ptr, idx`` with the distances ``dist``, ascending neighbour index, ``k``
included), whichever way the engine found them.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from .planar import TINY, clip, norm, saturate_unit, sign, sort_small, unit


@njit(cache=True)
def forage(xk, yk, wx, wy, gx, gy, push_x, push_y, lam, beta, v_max):
    """Foraging velocity (MODEL.md §4.5):
    ``v = lambda h(w_k - x_k) + beta v^g_k + push``, ``||v|| <= v_max``, with ``h`` the
    saturated approach and ``push`` spacing and separation (:func:`push`)."""
    zx, zy = saturate_unit(wx - xk, wy - yk)
    return clip(lam * zx + beta * gx + push_x, lam * zy + beta * gy + push_y, v_max)


@njit(cache=True)
def push(dx, dy, sx, sy, gamma, gamma_sep):
    """The school's push on prey ``k``: ``gamma delta_k + gamma_sep s_k``, spacing (eq. 2)
    and separation with gains of their own (MODEL.md §4.4, REVISED in docs/model.md: at
    ``gamma_sep = gamma`` the prey squeezed in a closed ring come within 0.04 m)."""
    return gamma * dx + gamma_sep * sx, gamma * dy + gamma_sep * sy


@njit(cache=True, inline="always")
def nearest_threat(xk, yk, threats, t0, t1):
    """The entry of ``threats[t0:t1]`` nearest ``(xk, yk)`` (the first of a tie)."""
    best, near = np.inf, t0
    for q in range(t0, t1):
        d = norm(threats[q, 0] - xk, threats[q, 1] - yk)
        if d < best:
            best, near = d, q
    return near


@njit(cache=True)
def evade(xk, yk, threats, threat_ids, q0, q1, pred_vel, push_x, push_y, lambda_e, eta,
          v_max):
    """Multi-threat evasion with the fountain side (MODEL.md §4.6).

    ``e_k = sum_p u(x_k - x_p)/||x_k - x_p||`` over the threats ``threats[q0:q1]`` (the
    positions prey ``k`` knows, predators ``threat_ids``); ``c_k = sign(e^T
    (v_p*)^perp)`` of the nearest threat ``p*`` (``pred_vel`` its velocity: dodge to the
    side of its track the prey is already on);
    ``v = lambda_e u(e_k + eta c_k e_k^perp) + push`` (:func:`push`), ``||v|| <= v_max``.
    """
    ex, ey = 0.0, 0.0
    for q in range(q0, q1):
        ax, ay = xk - threats[q, 0], yk - threats[q, 1]
        d = math.sqrt(ax * ax + ay * ay)
        if d > 0:
            w = 1.0 / d
            ex += w * (ax / d)
            ey += w * (ay / d)
    near = threat_ids[nearest_threat(xk, yk, threats, q0, q1)]
    c = sign(pred_vel[near, 0] * ey - pred_vel[near, 1] * ex)
    ec = eta * c
    ux, uy = unit(ex + ec * (-ey), ey + ec * ex)
    return clip(lambda_e * ux + push_x, lambda_e * uy + push_y, v_max)


@njit(cache=True)
def hover(xk, yk, edge, sx, sy, lam, v_max):
    """An escaped prey's velocity (MODEL.md §4.7): a saturated approach to the nearest
    point of the band at ``edge`` outside the arena (safe, out of the predators'
    sight), with separation ``s = gamma_sep s_k``."""
    hx, hy = min(max(xk, -edge), edge), min(max(yk, -edge), edge)
    if abs(yk) > abs(xk):
        hy = sign(yk) * edge
    else:
        hx = sign(xk) * edge
    zx, zy = saturate_unit(hx - xk, hy - yk)
    return clip(lam * zx + sx, lam * zy + sy, v_max)


@njit(cache=True, inline="always")
def alarm_sources(k, member, ptr, idx, dist, r_c, dptr, dp, best, src, heard):
    """The one-hop alarm of prey ``k`` (MODEL.md §4.6): for each predator some member of
    ``N_k`` detects (``k`` itself included), the nearest such neighbour, whose
    measurement ``k`` uses.

    ``dptr, dp``: the predators each prey detects (CSR, ascending). Writes the source of
    predator ``p`` to ``src[p]`` (and its distance to ``best[p]``; both must come in as
    -1 and inf) and the predators heard, ascending, to ``heard``; returns their number.
    """
    nh = 0
    if member[k]:
        for q in range(ptr[k], ptr[k + 1]):
            l = idx[q]
            if member[l] and dist[q] <= r_c:
                for j in range(dptr[l], dptr[l + 1]):
                    p = dp[j]
                    if src[p] < 0:
                        heard[nh] = p
                        nh += 1
                        best[p] = dist[q]
                        src[p] = l
                    elif dist[q] < best[p]:
                        best[p] = dist[q]
                        src[p] = l
        if nh > 1:
            sort_small(heard[:nh])
    return nh


@njit(cache=True)
def alarm_memory(ttl_old, heard_now, t_alarm, dt):
    """Remaining life of prey ``k``'s knowledge of a predator: ``t_alarm`` when heard
    this step, else the old life less ``dt`` (never below 0)."""
    if heard_now:
        return t_alarm
    return max(ttl_old - dt, 0.0)


@njit(cache=True)
def alarm_live(ttl, heard_now):
    """A remembered predator is a live threat while heard or its life lasts."""
    return heard_now or ttl > TINY
