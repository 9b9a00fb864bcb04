"""Predator behaviour: cooperative hunting by a state machine (paper Sec. III, Table I).

MODEL.md §5. States per predator: ``S0`` chase, ``S1`` encircle, ``S2`` trap, ``S3``
attack and ``RETURN``. Each function is one rule of one episode's pod; what a predator
sees comes as lists by predator (``vptr``; ``vn`` the prey, ascending, ``vg``/``vd``
their measured distances from ``x^g_l`` and from ``x^p_l``).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from .planar import TINY, TWO_PI, clip, find, norm, remainder, saturate_unit, unit, wrap

S0, S1, S2, S3, RETURN = 0, 1, 2, 3, 4
STATE_NAMES = ("S0", "S1", "S2", "S3", "RETURN")
#: The state machine the rules below run (MODEL.md §5.5; the paper's Fig. 1), one edge
#: per (from, to) with its guard: :func:`transition`, :func:`select_trap`,
#: :func:`attack_turn` and the kernel's all -> RETURN, none else (tested edge by edge).
TRANSITIONS = (
    (S0, S1, "||x^g - x^p|| <= r1"),
    (S1, S2, "an outlier between R + r_g and its reach"),
    (S1, S3, "its turn, ring closed, in open water (or after t_wait)"),
    (S3, S1, "attack over, school within r1 (after_attack: encircle-near)"),
    (S2, S1, "outlier back within R, killed or escaped"),
    (S3, S0, "attack over (encircle-near: beyond r1), or school lost"),
    (S1, S0, "attack over (encircle-near: beyond r1), or school lost"),
    (S2, S0, "school lost"),
    (S0, RETURN, "no prey in sight, or the hunt has lasted t_hunt"),
    (S1, RETURN, "no prey in sight, or the hunt has lasted t_hunt"),
    (S2, RETURN, "no prey in sight, or the hunt has lasted t_hunt"),
    (S3, RETURN, "no prey in sight, or the hunt has lasted t_hunt"),
)
#: Trap circling sides, in the order of the schema's ``predators.c3_rule``.
C3_AWAY, C3_PRINTED = 0, 1
#: What the pod does when an attack ends, in the order of ``predators.after_attack``.
AFTER_CHASE, AFTER_NEAR = 0, 1


@njit(cache=True)
def attack_over(mode, kills, target_gone, t, t_entered, t_attack):
    """The running attack ends (MODEL.md §5.5): its predator killed, its target was
    killed or escaped, or it has lasted ``t_attack``."""
    return mode == S3 and (kills > 0 or target_gone or t - t_entered >= t_attack - TINY)


@njit(cache=True)
def transition(old, dwelt, trap_gone, trapped_g, attack_done, dist_g, r_back, r1, r_lost,
               after=AFTER_CHASE):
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
    r_back, r1, r_lost : float
        The distance from ``x^g`` a trapped outlier is back within (the school's radius
        ``R``, :func:`school_radius`), the encircle distance and the distance the school
        is lost at.
    after : int
        ``AFTER_CHASE``: when an attack ends the whole pod chases again, the paper's
        cycle; ``AFTER_NEAR``: it chases only where the school is beyond ``r1``.

    Returns
    -------
    new : int
    dwelt : bool
        Still dwelt (False once a transition fired: a state entered has not dwelt).
    """
    # the attack over: the whole pod chases again (the paper's cycle), or only where the
    # school is out of reach (MODEL.md §5.5 REVISED), overriding the dwell time; a
    # predator that traps drives its outlier on
    new = old
    if attack_done and old != RETURN and old != S0 and old != S2:
        new = S1 if after == AFTER_NEAR and dist_g <= r1 else S0
    # S2 -> S1: outlier back in the school, killed or escaped
    if new == S2 and (trap_gone or (dwelt and trapped_g <= r_back)):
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
def trapped_distance(p, trap, vptr, vn, vg):
    """Measured distance from ``x^g_p`` of the outlier ``trap`` (inf if ``p`` does not
    see it)."""
    j = find(vn, vptr[p], vptr[p + 1], max(trap, 0))
    return vg[j] if j >= 0 else np.inf


@njit(cache=True)
def school_extent(p, vptr, vg, r_school, r_out):
    """How far the school reaches from ``x^g_p`` as predator ``p`` sees it (docs/model.md
    §5.6): its farthest prey in sight (measured distances ``vg``) within ``r_out`` (an
    outlier beyond is not in the school), and no farther than the radius ``r_school`` of
    its count at its spacing (:func:`~baitball.models.spacing.school_radius`), which a
    school in a fountain or in flight overshoots; 0 with none in sight."""
    e = 0.0
    for j in range(vptr[p], vptr[p + 1]):
        if vg[j] <= r_out:
            e = max(e, vg[j])
    return min(e, r_school)


@njit(cache=True)
def ring_hold(P, r_d):
    """The widest ring a pod of ``P`` holds (docs/model.md §5.6): each predator on it
    keeps off the prey within their detection radius ``r_d`` of it, an arc of ``2 r_d``,
    so ``P`` of them close a circumference of ``2 P r_d``: radius ``P r_d / pi``."""
    return P * r_d / math.pi


@njit(cache=True)
def ring_radii(extent, r1, r2, r_lost, clear, hold):
    """The pod's radii about ``x^g`` in the school's own terms (docs/model.md §5.6,
    ``predators.ring_clear``): the tight ring's ``r2`` clears the school's ``extent``
    (:func:`school_extent`) by at least ``clear``, as far as the pod can hold a ring
    (``hold``, :func:`ring_hold`); where it grows for that, the wide ring's ``r1`` and
    the distance the school is lost at, ``r_lost``, grow by as much, so that each keeps
    its distance beyond the tight ring. Returns ``(r1, r2, r_lost)``: as given with
    ``clear`` unset (negative), and for a school of the paper's 16 (``R`` 2.1 m) with
    ``clear`` under 0.4 m."""
    grow = max(min(extent + clear, hold) - r2, 0.0) if clear >= 0.0 else 0.0
    return r1 + grow, r2 + grow, r_lost + grow


@njit(cache=True)
def trap_reach(r_out, r_g, r3, r_lost):
    """How far out of ``x^g`` an outlier is trapped (docs/model.md §5.5): up to one
    ``r_g`` beyond the distance ``r_out`` it is an outlier from, and no farther than a
    trapper behind it (at ``r3``) can be without losing the school (``r_lost``).
    Farther out, a prey that flees the pod outruns a trapper coming round it."""
    return min(r_out + r_g, r_lost - r3)


@njit(cache=True)
def select_trap(new, dwelt, trap, vptr, vn, vg, vd, N, r_out, r_far, r2):
    """S1 -> S2 (MODEL.md §5.5, docs/model.md §5.5 REVISED), one outlier at a time, as
    the attack: when no predator traps, the farthest outlier from ``x^g`` (clearly out
    of the school: beyond ``r_out[p]``, the school's radius as predator ``p`` sees it
    plus ``r_g``; within ``1.5 r2`` of a free encircling predator) goes to its nearest
    such predator. An outlier beyond ``r_far[p]`` (:func:`trap_reach`) is let go: the
    trapper could not come round it in time. Updates ``new`` and ``trap`` in place."""
    P = new.shape[0]
    for p in range(P):
        if new[p] == S2:
            return
    lim = 1.5 * r2
    star, far = -1, -np.inf
    for p in range(P):
        if new[p] == S1 and dwelt[p]:
            for j in range(vptr[p], vptr[p + 1]):
                if r_out[p] < vg[j] <= r_far[p] and vd[j] <= lim and vg[j] > far:
                    far, star = vg[j], vn[j]
    if star < 0:
        return
    dbest, trapper = np.inf, 0
    for p in range(P):
        if new[p] == S1 and dwelt[p]:
            j = find(vn, vptr[p], vptr[p + 1], star)
            if j >= 0 and r_out[p] < vg[j] <= r_far[p] and vd[j] <= lim and vd[j] < dbest:
                dbest, trapper = vd[j], p
    new[trapper] = S2
    trap[trapper] = star


@njit(cache=True)
def attack_turn(new, dwelt, dist_g, gap, rr, r2, ring_tol, gap_tol, visible_any, open_water,
                waited):
    """S1 -> S3 by turns (MODEL.md §5.5, REVISED): predator ``rr mod P`` attacks from
    S1 when nobody attacks and the ring is closed (:func:`ring_closed`: every predator
    but one that traps within ``ring_tol`` of its tight orbit ``r2`` (by predator), the
    largest angular ``gap`` between them at most ``(1 + gap_tol) 2 pi / P``), it has
    dwelt, and some prey is visible; in ``open_water`` (:func:`in_open_water`), or once
    it has ``waited`` ``t_wait`` for it (docs/model.md §5.6). Returns whether it goes."""
    turn = rr % new.shape[0]
    return visible_any and (open_water or waited) and new[turn] == S1 and dwelt[turn] \
        and ring_closed(new, dist_g, gap, r2, ring_tol, gap_tol)


@njit(cache=True)
def in_open_water(r2, gx, gy, edge):
    """The school at ``x^g = (gx, gy)`` is in open water: the tight ring of radius ``r2``
    about it lies whole inside the square of half width ``edge`` the pod hunts in
    (:func:`hunt_edge`), clipped by no wall along any bearing (:func:`orbit`)."""
    return max(abs(gx), abs(gy)) + r2 <= edge


@njit(cache=True)
def ring_closed(mode, dist_g, gap, orbit, ring_tol, gap_tol):
    """The ring is closed: the whole pod in S1, each within ``ring_tol`` of its
    ``orbit`` (by predator, :func:`orbit` along its bearing), but
    for a predator that traps (S2), and the largest angular ``gap`` between those in S1
    at most ``(1 + gap_tol) 2 pi / P``."""
    P = mode.shape[0]
    closed = gap <= (1.0 + gap_tol) * TWO_PI / P
    for q in range(P):
        closed = closed and (mode[q] == S2 or (mode[q] == S1
                                               and abs(dist_g[q] - orbit[q]) <= ring_tol))
    return closed


@njit(cache=True)
def tightens(tight, mode, dist_g, gap, r1, ring_tol, gap_tol):
    """The ring's radius (docs/model.md §5.4, "The ring forms wide"): the encircling
    predators hold the orbit ``r1`` (by predator, along its bearing), where the chase hands them over and beyond the prey's
    sight of them, until the whole pod is on it within ``ring_tol`` and evenly spread
    (the largest ``gap`` at most ``(1 + gap_tol) 2 pi / P``); then the ring tightens to
    ``r2`` and stays tight until the whole pod chases again or goes home (a predator
    that lost the school rejoins the tight ring). Returns whether it is tight after the
    step (``tight`` before it; ``mode`` the states after it)."""
    hunting = False
    for q in range(mode.shape[0]):
        hunting = hunting or (mode[q] != S0 and mode[q] != RETURN)
    return hunting and (tight or ring_closed(mode, dist_g, gap, r1, ring_tol, gap_tol))


@njit(cache=True)
def hunt_edge(arena, v_max, omega_max, unicycle):
    """Half the width of the square the pod hunts in (docs/model.md §5.1): the arena's,
    less a unicycle's turning radius ``v_max / omega_max``, so that it can still turn at
    its wall (a point mass turns at once)."""
    return arena - (v_max / omega_max if unicycle else 0.0)


@njit(cache=True)
def ring_radius(tight, open_water, waited, r1, r2, room, herd):
    """The ring's radius along a predator's bearing (docs/model.md §5.4, §5.6), before
    the wall cuts it to the ``room`` there (:func:`room`): the wide ``r1`` while it
    forms; once formed (``tight``), the tight ``r2`` with the school in ``open_water``
    (:func:`in_open_water`) or once the attacker's turn has ``waited`` ``t_wait`` for
    it. Else the school is by a wall and the ring herds it out: wide (``r1``) where the
    wall leaves it room, beyond the prey's sight, and at ``herd`` (within their sight,
    ``R(n) + r_d / 2``) where the wall is nearer, so that the school flees the wall."""
    if not tight:
        return r1
    if open_water or waited:
        return r2
    return r1 if room >= r1 else herd


@njit(cache=True)
def room(gx, gy, px, py, arena):
    """The distance from ``x^g = (gx, gy)`` to the edge of the square of half width
    ``arena`` along the bearing of the predator at ``(px, py)``; 0 beyond the edge, inf
    for a predator at ``x^g`` (no bearing)."""
    ux, uy = unit(px - gx, py - gy)
    d = np.inf
    if ux != 0.0:
        d = min(d, ((arena if ux > 0.0 else -arena) - gx) / ux)
    if uy != 0.0:
        d = min(d, ((arena if uy > 0.0 else -arena) - gy) / uy)
    return max(d, 0.0)


@njit(cache=True)
def orbit(r, gx, gy, px, py, arena):
    """The ring's radius about ``x^g = (gx, gy)`` along the bearing of the predator at
    ``(px, py)``: ``r`` (:func:`ring_radius`), or less where the arena's edge along that
    bearing is nearer (:func:`room`), so that a school pressed to a wall or into a corner
    can be ringed by a pod that hunts inside the arena, while the ring keeps its radius
    on the open side and leaves the school a way out (docs/model.md §5.4, §5.6)."""
    return min(r, room(gx, gy, px, py, arena))


@njit(cache=True)
def ring_gap(ringed, xp, gx, gy):
    """The largest angle [rad] between angularly consecutive ringed predators seen from
    ``x^g = (gx, gy)``: ``2 pi / n`` for an even ring of n, ``2 pi`` below two."""
    P = xp.shape[0]
    ang = np.empty(P)
    for j in range(P):
        ang[j] = math.atan2(xp[j, 1] - gy, xp[j, 0] - gx)
    n, gap = 0, 0.0
    for i in range(P):
        if not ringed[i]:
            continue
        n += 1
        nxt = TWO_PI
        for j in range(P):
            if ringed[j] and j != i:
                d = remainder(ang[j] - ang[i], TWO_PI)
                if d == 0.0 and j < i:  # the same angle: j came first, i's next is beyond
                    d = TWO_PI
                nxt = min(nxt, d)
        gap = max(gap, nxt)
    return gap if n >= 2 else TWO_PI


@njit(cache=True)
def slot_arc(l, ringed, xp, gx, gy, r2):
    """The signed arc [m] along the orbit ``r2`` from ringed predator ``l`` to its slot
    (counter-clockwise positive; MODEL.md §5.4, REVISED): the ringed predators, taken in
    angular order about ``x^g = (gx, gy)``, hold slots ``2 pi / n`` apart, the ring of
    slots turned to fit where they are (the circular mean of ``phi_j - 2 pi rank_j /
    n``), so that no predator has to pass another. 0 when ``l`` is alone on the ring."""
    P = xp.shape[0]
    ang = np.empty(P)
    n = 0
    for j in range(P):
        ang[j] = math.atan2(xp[j, 1] - gy, xp[j, 0] - gx)
        n += ringed[j]
    if n < 2:
        return 0.0
    s, c, rank_l = 0.0, 0.0, 0
    for j in range(P):
        if not ringed[j]:
            continue
        rank = 0  # ringed predators before j counter-clockwise from -pi, ties by index
        for i in range(P):
            if ringed[i] and (ang[i] < ang[j] or (ang[i] == ang[j] and i < j)):
                rank += 1
        if j == l:
            rank_l = rank
        a = ang[j] - TWO_PI * rank / n
        s += math.sin(a)
        c += math.cos(a)
    return r2 * wrap(math.atan2(s, c) + TWO_PI * rank_l / n - ang[l])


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
def chase(px, py, gx, gy, vgx, vgy, t_lead, v):
    """S0 chase (Table I, docs/model.md §5.4 REVISED): head for where the predator, at
    speed ``v``, meets the school on its way, ``v^d = u(x^g + T v^g - x^p)``, ``v^g``
    the school's velocity as the predator sees it (the change of its ``x^g`` over the
    step) and ``T`` the interception time (:func:`intercept_time`), at most ``t_lead``;
    the pod comes across the school's way to block it rather than from behind.
    ``t_lead = 0`` is the paper's ``u(x^g - x^p)``."""
    T_c = max(0.0, -(gx * vgx + gy * vgy) / max(vgx * vgx + vgy * vgy, TINY))
    T = min(max(intercept_time(gx - px, gy - py, vgx, vgy, v), T_c), t_lead)
    return unit(gx + T * vgx - px, gy + T * vgy - py)


@njit(cache=True)
def intercept_time(dx, dy, vgx, vgy, v):
    """The least ``T >= 0`` at which a pursuer of speed ``v`` meets a target ``d`` away
    moving at ``v^g``: the root of ``|d + T v^g| = v T``; inf when it cannot (the
    target as fast and drawing away)."""
    a = vgx * vgx + vgy * vgy - v * v
    b = 2.0 * (dx * vgx + dy * vgy)
    c = dx * dx + dy * dy
    if c == 0.0:
        return 0.0
    if abs(a) < TINY:  # as fast: one root, if closing
        return -c / b if b < 0.0 else np.inf
    disc = b * b - 4.0 * a * c
    if disc < 0.0:
        return np.inf
    sq = math.sqrt(disc)
    lo, hi = (-b - sq) / (2.0 * a), (-b + sq) / (2.0 * a)
    if a < 0.0:  # the pursuer is faster: one root of each sign, the positive one
        return max(lo, hi)
    return min(lo, hi) if min(lo, hi) >= 0.0 else np.inf


@njit(cache=True)
def encircle(px, py, gx, gy, c2, r2, k_rad, arc, k_slot, alone):
    """S1 encircle (Table I, MODEL.md §5.4 REVISED), on the orbit of radius ``r2`` about
    ``x^g`` with the radial term that holds it in discrete time.

    Alone on the ring, the paper's circling: ``v^d = u(c2 a1 + k_rad (r2 - r) a2)``,
    ``a1 = u((x^p - x^g)^perp)``, ``a2 = u(x^p - x^g)``. With others, each holds its
    slot, ``arc`` [m] away along the orbit (:func:`slot_arc`): ``v^d = h(k_slot arc a1 +
    k_rad (r2 - r) a2)``, saturated rather than normalised so that a predator at its slot
    stays there."""
    ox, oy = px - gx, py - gy
    r = norm(ox, oy)
    a1x, a1y = unit(-oy, ox)
    a2x, a2y = unit(ox, oy)
    kr = k_rad * (r2 - r)
    if alone:
        return unit(c2 * a1x + kr * a2x, c2 * a1y + kr * a2y)
    kt = k_slot * arc
    return saturate_unit(kt * a1x + kr * a2x, kt * a1y + kr * a2y)


@njit(cache=True)
def trap_outlier(px, py, wx, wy, gx, gy, r3, c3_rule):
    """S2 trap (Table I): come round the outlier ``w`` to its far side from ``x^g`` and
    drive it back, ``v^d`` a unit vector.

    ``c3_rule``: ``C3_AWAY`` (MODEL.md DECISION, docs/model.md §5.5 REVISED) circles the
    short way round to the outlier's side away from ``x^g``, ``c3 = -sign((w - x^g)^T
    (x^p - w)^perp)``, and drives: within 60 deg of that side it steers to the driving
    point ``w + r3 u(w - x^g)``, so that the outlier flees it towards the school; from
    afar (beyond ``1.5 r3``) it makes for the tangent of the circle of radius ``1.5 r3``
    about ``w`` on that side, not at ``w``, which would drive the outlier out. Inside
    ``r3`` it backs off, else it circles, ``v^d = c3 u((w - x^p)^perp)``.
    ``C3_PRINTED`` is Table I as printed: the sign ``c3 = sign((w - x^g)^T (x^p -
    w)^perp)``, which pushes the outlier out, approaching ``w`` straight from beyond
    ``1.5 r3``, no drive.
    """
    zx, zy = wx - px, wy - py
    dz = norm(zx, zy)
    side = (px - wx) * (wy - gy) - (py - wy) * (wx - gx)
    away = c3_rule != C3_PRINTED
    c3 = (-1.0 if side > 0 else 1.0) if away else (1.0 if side > 0 else -1.0)
    ax, ay = unit(wx - gx, wy - gy)
    if away and -(zx * ax + zy * ay) >= 0.5 * dz:
        return unit(wx + r3 * ax - px, wy + r3 * ay - py)
    if dz < r3:
        ux, uy = unit(zx, zy)
        return -ux, -uy
    ux, uy = unit(zx, zy)
    if dz <= 1.5 * r3:
        return -c3 * uy, c3 * ux
    if not away:
        return ux, uy
    s = 1.5 * r3 / dz
    c = math.sqrt(1.0 - s * s)
    return c * ux - c3 * s * uy, c * uy + c3 * s * ux


@njit(cache=True)
def attack(px, py, wx, wy, vwx, vwy, t_intercept):
    """S3 attack: intercept, ``v^d = u(w + t_i v_w - x^p)``, aimed ``t_i`` seconds
    (``t_intercept``) ahead of the node of interest (MODEL.md §5.4 wrote ``dt``: a lead
    of one step, which would change with ``dt``)."""
    return unit(wx + t_intercept * vwx - px, wy + t_intercept * vwy - py)


@njit(cache=True)
def go_home(px, py, hx, hy):
    """RETURN: a saturated approach ``h(home - x^p)``, so the predator stops at home."""
    return saturate_unit(hx - px, hy - py)


@njit(cache=True)
def desired_direction(mode, px, py, gx, gy, vgx, vgy, wx, wy, vwx, vwy, hx, hy, c2, arc,
                      alone, r2, k_rad, k_slot, t_lead, v_chase, r3, c3_rule, t_intercept):
    """``v^d`` of the predator's state (Table I); ``v_chase`` the speed it chases at."""
    if mode == S0:
        return chase(px, py, gx, gy, vgx, vgy, t_lead, v_chase)
    if mode == S1:
        return encircle(px, py, gx, gy, c2, r2, k_rad, arc, k_slot, alone)
    if mode == S2:
        return trap_outlier(px, py, wx, wy, gx, gy, r3, c3_rule)
    if mode == S3:
        return attack(px, py, wx, wy, vwx, vwy, t_intercept)
    return go_home(px, py, hx, hy)


@njit(cache=True)
def inside(px, py, vx, vy, arena, wall):
    """The arena's wall for a hunting predator (docs/model.md §5, "The pod stays in the
    arena"): within ``wall`` of an edge, the velocity's component out across that edge
    is scaled by ``(arena - |x|) / wall``, zero at the edge, so the pod hunts inside
    the arena (the paper's frames) and keeps clear of the escaped prey hovering beyond
    it; the component along the edge and any inward one are kept."""
    return _fade(px, vx, arena, wall), _fade(py, vy, arena, wall)


@njit(cache=True, inline="always")
def _fade(x, v, arena, wall):
    # one axis of inside: v, its outward part faded within wall of the edge
    room = arena - abs(x)
    return v * max(room, 0.0) / wall if room < wall and x * v > 0.0 else v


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
