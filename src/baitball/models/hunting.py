"""Published pursuit rules for the pod, as plug-ins of the paper's state machine
(``predators.strategy``; docs/strategies.md, with each rule's source and how well it is
sourced: [V] read in a source text, [I] from a public re-implementation, [R] our own
reconstruction).

The contract (docs/model.md §10). A rule is one function of one predator ``q`` of one
episode. It reads its own position (and the pod's positions through the pod's graph), the
prey it senses (``vn[j0:j1]``, ascending, with the pod's track ``xm`` of each: the step's
measurements averaged and adapted, MODEL.md §5.2) and their velocities, and what its
network tells it (``x^g_q``, the school's centre). It returns a desired velocity,
``||v|| <= v_max``. The kernel then applies obstacle avoidance and the vehicle layer as
for the paper's predators.

Bookkeeping: a predator under a plug-in rule is in ``S0`` ("hunting") while any prey is
in the pod's sight and goes home (``RETURN``, the paper's ``go_home`` with separation)
when none is, so that episodes end as the paper's do; it never enters S1-S3, and the
pod's ``attacks`` stay 0.

The target of every rule is the nearest prey the predator senses (:func:`nearest`), by
its tracked position; its velocity is the velocity it flew last step (the prey's evasion
likewise reads the predators'). A predator that senses none (a short ``r_sense``) heads
for ``x^g_q`` as if it were a prey at rest.
"""

from __future__ import annotations


import numpy as np
from numba import njit

from .planar import clip, norm, unit

#: Rules in the order of the schema's ``predators.strategy``.
PAPER, PURE_PURSUIT, PREDICTIVE_PURSUIT, WOLF_PACK, JANOSOV = 0, 1, 2, 3, 4


@njit(cache=True)
def nearest(px, py, vn, j0, j1, xm):
    """The prey of ``vn[j0:j1]`` nearest ``(px, py)`` by its track ``xm``; -1 if none (ties:
    the lower index)."""
    best, n = np.inf, -1
    for j in range(j0, j1):
        d = norm(xm[vn[j], 0] - px, xm[vn[j], 1] - py)
        if d < best:
            best, n = d, vn[j]
    return n


@njit(cache=True)
def predicted(ex, ey, vex, vey, px, py, v_max):
    """Reynolds' (1999) predicted position of a target ``e`` moving at ``v_e`` seen from
    ``p``: ``e + v_e T``, ``T = ||e - p|| / v_max`` [V]. His pursuit seeks that point and
    his evasion flees it (``v_max`` the speed of the one who seeks or flees)."""
    T = norm(ex - px, ey - py) / v_max
    return ex + vex * T, ey + vey * T


@njit(cache=True)
def pure_pursuit(px, py, ex, ey, v_max):
    """Pure pursuit [V] (Kaushik, "A Modern Chase Algorithm"): head straight at the
    target, ``v = v_max u(e - p)``."""
    ux, uy = unit(ex - px, ey - py)
    return v_max * ux, v_max * uy


@njit(cache=True)
def predictive_pursuit(px, py, ex, ey, vex, vey, v_max):
    """Predictive pursuit [V] (Reynolds 1999, "Steering behaviors", *pursue*): seek where
    the target will be, ``v = v_max u(e + v_e T - p)``, ``T = ||e - p|| / v_max``
    (:func:`predicted`)."""
    tx, ty = predicted(ex, ey, vex, vey, px, py, v_max)
    return pure_pursuit(px, py, tx, ty, v_max)


@njit(cache=True)
def wolf_pack(q, xp, dist, r_link, ex, ey, r_s, band, v_max):
    """Muro et al. 2011's two rules (rules [V], Behav. Processes 88:192, as reported; the
    form [R]).

    (1) Move toward the prey until the minimum safe distance ``r_s``; (2) there, move away
    from the other wolves in position. Here: ``d_i = u(e - x_i)`` while ``||e - x_i|| >
    r_s``, else ``d_i = -sum_j u(x_j - x_i)`` over the teammates ``j`` the predator is
    linked to (``dist[j] <= r_link``, the row of the pod's graph) within ``r_s + band``
    of the prey; ``v = v_max u(d_i)`` (zero, holding position, with no wolf in position).
    The source's equations and values were not found: ``r_s`` defaults to the pod's trap
    radius ``r3``. Muro's wolves kill when the prey runs into one; so do these (no rule
    closes in past ``r_s``).
    """
    px, py = xp[q, 0], xp[q, 1]
    if norm(ex - px, ey - py) > r_s:
        return pure_pursuit(px, py, ex, ey, v_max)
    dx, dy = 0.0, 0.0
    for j in range(xp.shape[0]):
        if j != q and dist[j] <= r_link and norm(ex - xp[j, 0], ey - xp[j, 1]) <= r_s + band:
            ux, uy = unit(xp[j, 0] - px, xp[j, 1] - py)
            dx -= ux
            dy -= uy
    ux, uy = unit(dx, dy)
    return v_max * ux, v_max * uy


@njit(cache=True)
def janosov(q, xp, dist, r_link, ex, ey, vex, vey, v_esc, tau, r_rep, c_rep, v_max):
    """The chaser of Janosov et al. 2017 (NJP 19 053003) as re-implemented [I]
    (chengyh23/ME-MFRL ``baseline/janosov.py``; the paper's equations were not readable).

    Chase the escaper's predicted point ``r_p = r_e + v_max^e u(v_e) tau`` (``v_e`` its
    velocity, ``v_max^e = v_esc`` its speed limit), ``v = v_max^c u(r_p - r_i)``, plus the chaser-chaser repulsion ``C v_max^c (r_i - r_j) / d^3`` from each
    linked teammate (``dist[j] <= r_link``) closer than ``R = r_rep``; ``||v|| <=
    v_max``. The source calls R = 0.2 and C = 0.5 "arbitrary" (and comments the
    repulsion out); here ``R`` is the pod's separation radius and ``C`` keeps ``C/R^2 =
    12.5``. Its soft walls are left out (the arena is open: prey escape).
    """
    px, py = xp[q, 0], xp[q, 1]
    hx, hy = unit(vex, vey)
    vx, vy = pure_pursuit(px, py, ex + v_esc * tau * hx, ey + v_esc * tau * hy, v_max)
    for j in range(xp.shape[0]):
        d = dist[j]
        if j != q and d <= r_link and 0.0 < d < r_rep:
            s = c_rep * v_max / (d * d * d)
            vx += s * (px - xp[j, 0])
            vy += s * (py - xp[j, 1])
    return clip(vx, vy, v_max)


@njit(cache=True)
def velocity(p, q, xp, dist, vn, j0, j1, xm, vel, gx, gy):
    """The desired velocity of hunting predator ``q`` under ``p.predators_strategy`` (not
    the paper's), from the contract's inputs (module docstring): ``xp`` the pod's
    positions, ``dist`` the row of ``q`` in the pod's graph (inf where a link is cut),
    ``vn[j0:j1]`` the prey it senses, ``xm`` the pod's track of every prey, ``vel`` the
    prey's velocities, ``(gx, gy)`` its ``x^g``."""
    kind, v_max = p.predators_strategy, p.predators_v_max
    px, py = xp[q, 0], xp[q, 1]
    n = nearest(px, py, vn, j0, j1, xm)
    ex, ey, vex, vey = gx, gy, 0.0, 0.0
    if n >= 0:
        ex, ey, vex, vey = xm[n, 0], xm[n, 1], vel[n, 0], vel[n, 1]
    if kind == PURE_PURSUIT:
        return pure_pursuit(px, py, ex, ey, v_max)
    if kind == PREDICTIVE_PURSUIT:
        return predictive_pursuit(px, py, ex, ey, vex, vey, v_max)
    if kind == WOLF_PACK:
        return wolf_pack(q, xp, dist, p.predators_r_comm, ex, ey, p.predators_wolf_pack_r_s,
                         p.predators_wolf_pack_band, v_max)
    return janosov(q, xp, dist, p.predators_r_comm, ex, ey, vex, vey, p.prey_v_max,
                   p.predators_janosov_tau, p.predators_janosov_r_rep,
                   p.predators_janosov_c_rep, v_max)
