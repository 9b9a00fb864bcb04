"""Published schooling and escape rules for the prey, as plug-ins of the paper's forage
and evade (``prey.strategy``; docs/strategies.md, with each rule's source and how well it
is sourced: [V] read in a source text, [I] from a public re-implementation, [R] our own
reconstruction).

The contract (docs/model.md §10). A rule is one function of one prey ``k`` of one
episode, called while the hunt is on and ``k`` is in the arena. It reads its own state
(position ``x[k]``, velocity ``vel[k]``: the velocity it flew last step, whose direction
is its heading), what it senses: the neighbour lists the kernel found (CSR ``ptr, idx``
with the distances ``dist``, ``k`` included, pairs an obstacle hides left out; only the
``member`` prey count, the network's) and the threats it knows (the predators it
detects within ``r_d`` or hears of by the one-hop alarm, ``threats[t0:t1]`` at their
known positions, ``threat_ids`` their indices into ``pred_vel``), and what its network
tells it: the food estimate ``w_k`` (and ``v^g_k``). It returns a desired velocity,
``||v|| <= v_max``, or for Couzin's rule, which limits the turn rate, the velocity after
turning at most ``theta dt``. The kernel then applies obstacle avoidance and the vehicle
layer as for the paper's prey; escaped prey hover and the survivors fly back to the food
by the paper's rules, whatever the strategy (MODEL.md §4.7: the end needs them to settle
there, which a constant-speed rule cannot).

Goals. Couzin's, Vicsek's and Reynolds' schools have no goal of their own: each gets
:func:`goal`, the paper's food attraction ``lambda h(w_k - x_k)`` while no threat is
known, else Reynolds' *evade* from the nearest threat with the weight ``lambda_e``, so
that the episode can resolve and the school can run [R]. Domenici's rule is an escape
only: with no threat the prey forages as the paper's (:func:`~.prey.forage`).

Random draws (Couzin's and Vicsek's angular noise): one standard normal ``xi`` per prey
and step, from the episode's stream after the paper's draws (the kernel's
``kernel.draws``); Vicsek's uniform is ``Phi(xi)``, the normal CDF.
"""

from __future__ import annotations

import math

from numba import njit

from .hunting import predicted
from .prey import forage, nearest_threat
from .planar import TINY, clip, norm, saturate_unit, sign, tie_direction, unit, wrap

#: Rules in the order of the schema's ``prey.strategy``.
PAPER, COUZIN, VICSEK, BOIDS, DOMENICI = 0, 1, 2, 3, 4


@njit(cache=True)
def draws(kind):
    """Does rule ``kind`` draw one normal per prey and step (its angular noise)?"""
    return kind == COUZIN or kind == VICSEK


@njit(cache=True)
def goal(xk, yk, wx, wy, threats, threat_ids, t0, t1, pred_vel, lam, lambda_e, v_max):
    """The goal added to a school without one (module docstring) [R]: ``lambda h(w_k -
    x_k)`` with no threat known; else ``lambda_e u(x_k - (x_p + v_p T))``, Reynolds' evade
    of the nearest threat ``p`` (``T = ||x_p - x_k|| / v_max``,
    :func:`~.hunting.predicted`)."""
    if t1 == t0:
        zx, zy = saturate_unit(wx - xk, wy - yk)
        return lam * zx, lam * zy
    q = nearest_threat(xk, yk, threats, t0, t1)
    n = threat_ids[q]
    fx, fy = predicted(threats[q, 0], threats[q, 1], pred_vel[n, 0], pred_vel[n, 1], xk, yk,
                       v_max)
    ux, uy = unit(xk - fx, yk - fy)
    return lambda_e * ux, lambda_e * uy


@njit(cache=True)
def heading(vx, vy, gx, gy, v_eps):
    """The unit heading of a prey: its velocity's, or below ``v_eps`` its goal's (at the
    start prey face the food), else ``+x``."""
    if norm(vx, vy) > v_eps:
        return unit(vx, vy)
    if norm(gx, gy) > 0:
        return unit(gx, gy)
    return 1.0, 0.0


@njit(cache=True)
def couzin(k, x, vel, ptr, idx, dist, member, hx, hy, gx, gy, r_r, r_o, r_a, alpha, theta,
           sigma, xi, dt, s):
    """Couzin et al. 2002 (J. theor. Biol. 218:1) [I]: zones of repulsion, orientation and
    attraction, a blind sector, a turn-rate limit (two implementations that agree, and
    FishSim's tests; the paper's text was not read).

    Neighbours ``j`` count only inside the field of perception, the angle between the
    heading ``h`` and ``r_ij = x_j - x_i`` at most ``alpha / 2``: zor ``|r_ij| < r_r``,
    zoo ``r_r <= |r_ij| < r_o``, zoa ``r_o <= |r_ij| < r_a``. With the zor occupied
    ``d = -sum u(r_ij)`` (repulsion only); else ``d_o = sum u(v_j)``, ``d_a = sum
    u(r_ij)``, ``d = (d_o + d_a) / 2`` when both are occupied, else the one that is, else
    ``h``. The goal ``g`` (:func:`goal`) is added as Couzin et al. 2005's informed
    individuals add theirs, ``d' = u(d) + g`` [R]; the direction gets a Gaussian angular
    noise ``sigma xi`` (wrapped), and the prey turns toward it by at most ``theta dt``
    (``alpha``, ``theta`` in degrees and degrees a second) and flies at the constant speed
    ``s``. A coincident neighbour repels along :func:`~.planar.tie_direction`, seen or not;
    at ``alpha = 360`` nothing is blind (no test, which rounding could fail straight
    behind).
    """
    blind = alpha < 360.0
    cos_half = math.cos(math.radians(alpha) / 2)
    rx, ry, ox, oy, ax, ay = 0.0, 0.0, 0.0, 0.0, 0.0, 0.0
    nr, no, na = 0, 0, 0
    for q in range(ptr[k], ptr[k + 1]):
        l = idx[q]
        d = dist[q]
        if l == k or not member[l] or d >= r_a:
            continue
        if d > 0:
            ux, uy = (x[l, 0] - x[k, 0]) / d, (x[l, 1] - x[k, 1]) / d
            if blind and ux * hx + uy * hy < cos_half:
                continue  # in the blind sector
        else:
            ux, uy = tie_direction(k, l)
        if d < r_r:
            rx, ry, nr = rx - ux, ry - uy, nr + 1
        elif d < r_o:
            vx, vy = unit(vel[l, 0], vel[l, 1])
            ox, oy, no = ox + vx, oy + vy, no + 1
        else:
            ax, ay, na = ax + ux, ay + uy, na + 1
    if nr > 0:
        dx, dy = rx, ry
    elif no > 0 and na > 0:
        dx, dy = 0.5 * (ox + ax), 0.5 * (oy + ay)
    elif no > 0:
        dx, dy = ox, oy
    elif na > 0:
        dx, dy = ax, ay
    else:
        dx, dy = hx, hy
    ux, uy = unit(dx, dy)
    dx, dy = ux + gx, uy + gy
    th = math.atan2(hy, hx)
    want = math.atan2(dy, dx) if norm(dx, dy) > 0 else th
    turn = wrap(want + sigma * xi - th)
    lim = math.radians(theta) * dt
    th = th + min(max(turn, -lim), lim)
    return s * math.cos(th), s * math.sin(th)


@njit(cache=True)
def vicsek(k, x, vel, ptr, idx, dist, member, hx, hy, gx, gy, r, eta, xi, v):
    """Vicsek et al. 1995 (PRL 75:1226) [V, the rule; I, the defaults]:
    ``theta_i(t + 1) = atan2(sum sin theta_j, sum cos theta_j) + Delta theta`` over the
    neighbours closer than ``r``, ``i`` itself included, at the constant speed ``v``.
    ``Delta theta ~ U[-eta/2, eta/2]`` [R: the form remembered from the paper] is
    ``eta (Phi(xi) - 1/2)``, ``Phi`` the normal CDF. The goal ``g`` (:func:`goal`) is
    added to the mean heading, ``u(sum u(v_j)) + g``, before the noise [R]; a neighbour
    at rest has no heading and adds nothing."""
    sx, sy = hx, hy
    for q in range(ptr[k], ptr[k + 1]):
        l = idx[q]
        if l != k and member[l] and dist[q] < r:
            ux, uy = unit(vel[l, 0], vel[l, 1])
            sx, sy = sx + ux, sy + uy
    ux, uy = unit(sx, sy)
    dx, dy = ux + gx, uy + gy
    th = math.atan2(dy, dx) if norm(dx, dy) > 0 else math.atan2(hy, hx)
    th += eta * (0.5 * math.erfc(-xi / math.sqrt(2.0)) - 0.5)
    return v * math.cos(th), v * math.sin(th)


@njit(cache=True)
def steer(tx, ty, vx, vy, v_max, f_max):
    """Reynolds' steering force toward the target direction ``t``: ``truncate(v_max u(t)
    - v, f_max)`` (Processing.org's *Flocking*; ``u(0) = 0``)."""
    ux, uy = unit(tx, ty)
    return clip(v_max * ux - vx, v_max * uy - vy, f_max)


@njit(cache=True)
def boids(k, x, vel, ptr, idx, dist, member, gx, gy, r_sep, r_nbr, w_sep, w_ali, w_coh,
          a_max, dt, v_max):
    """Reynolds' boids (1987) [V, the three rules], in the steering form of Processing.org's
    *Flocking* [I] (totoberni/COMP6216-Swaying-Swarms' reference).

    Over the neighbours closer than ``r_sep``: separation toward ``mean u(x_i - x_j) /
    d``; closer than ``r_nbr``: alignment toward ``mean v_j``, cohesion toward ``mean x_j
    - x_i``. Each is a :func:`steer` force of at most ``a_max dt`` a step (none without
    neighbours), and the goal ``g`` (:func:`goal`) is a seek of weight ``||g||``:
    ``v = truncate(v_i + w_sep f_sep + w_ali f_ali + w_coh f_coh + ||g|| f_g, v_max)``,
    ``v_i`` the velocity flown last step. A coincident neighbour is separated along
    :func:`~.planar.tie_direction`.
    """
    vx, vy = vel[k, 0], vel[k, 1]
    sx, sy, ax, ay, cx, cy = 0.0, 0.0, 0.0, 0.0, 0.0, 0.0
    ns, nn = 0, 0
    for q in range(ptr[k], ptr[k + 1]):
        l = idx[q]
        d = dist[q]
        if l == k or not member[l]:
            continue
        if d < r_sep:
            if d > 0:
                sx += (x[k, 0] - x[l, 0]) / (d * d)
                sy += (x[k, 1] - x[l, 1]) / (d * d)
            else:
                tx, ty = tie_direction(k, l)
                sx, sy = sx - tx / TINY, sy - ty / TINY
            ns += 1
        if d < r_nbr:
            ax, ay = ax + vel[l, 0], ay + vel[l, 1]
            cx, cy = cx + x[l, 0] - x[k, 0], cy + x[l, 1] - x[k, 1]
            nn += 1
    f = a_max * dt
    ox, oy = 0.0, 0.0
    if ns > 0 and norm(sx, sy) > 0:
        fx, fy = steer(sx, sy, vx, vy, v_max, f)
        ox, oy = ox + w_sep * fx, oy + w_sep * fy
    if nn > 0:
        fx, fy = steer(ax, ay, vx, vy, v_max, f)
        ox, oy = ox + w_ali * fx, oy + w_ali * fy
        fx, fy = steer(cx, cy, vx, vy, v_max, f)
        ox, oy = ox + w_coh * fx, oy + w_coh * fy
    wg = norm(gx, gy)
    if wg > 0:
        fx, fy = steer(gx, gy, vx, vy, v_max, f)
        ox, oy = ox + wg * fx, oy + wg * fy
    return clip(vx + ox, vy + oy, v_max)


@njit(cache=True)
def domenici(xk, yk, px, py, vpx, vpy, ratio):
    """The optimal escape direction of Domenici, Blagburn & Bacon 2011 (J. Exp. Biol.
    214:2463, p. 2467) [V, secondary: de Jong's RUG ASOSS 2021 notes]: turn away from the
    threat by ``theta_esc = 90 deg + arcsin(v_prey / v_pred)`` (``ratio``, held at 1:
    straight away, for a prey as fast or faster).

    [R]: measured from the bearing ``u = u(x_p - x_k)`` to the predator, to the side away
    from its track: ``d = R(s theta_esc) u`` with ``s = +1`` when ``c (u . v_p) >= 0``,
    ``c = sign((x_k - x_p) . v_p^perp)`` the side of the track the prey is on (the
    paper's fountain side), else ``s = -1``; a unit vector."""
    ux, uy = unit(px - xk, py - yk)
    th = 0.5 * math.pi + math.asin(min(ratio, 1.0))
    c = sign((xk - px) * (-vpy) + (yk - py) * vpx)
    if c * (ux * vpx + uy * vpy) < 0:
        th = -th
    cs, sn = math.cos(th), math.sin(th)
    return cs * ux - sn * uy, sn * ux + cs * uy


@njit(cache=True)
def velocity(p, k, x, vel, ptr, idx, dist, member, threats, threat_ids, t0, t1, pred_vel,
             wx, wy, vgx, vgy, push_x, push_y, xi):
    """The desired velocity of prey ``k`` under ``p.prey_strategy`` (not the paper's) from
    the contract's inputs (module docstring); ``push`` the paper's spacing and separation
    (:func:`~.prey.push`), which only Domenici's prey keep, ``xi`` the prey's normal of the
    step (0 for a rule without noise)."""
    kind, v_max, lam_e = p.prey_strategy, p.prey_v_max, p.prey_lambda_e
    xk, yk = x[k, 0], x[k, 1]
    if kind == DOMENICI:
        if t1 == t0:
            return forage(xk, yk, wx, wy, vgx, vgy, push_x, push_y, p.prey_lambda_,
                          p.prey_beta, v_max)
        q = nearest_threat(xk, yk, threats, t0, t1)
        n = threat_ids[q]
        ratio = p.prey_domenici_speed_ratio
        if ratio < 0:  # unset: the teams' speed limits
            ratio = v_max / p.predators_v_max
        dx, dy = domenici(xk, yk, threats[q, 0], threats[q, 1], pred_vel[n, 0],
                          pred_vel[n, 1], ratio)
        return clip(lam_e * dx + push_x, lam_e * dy + push_y, v_max)
    gx, gy = goal(xk, yk, wx, wy, threats, threat_ids, t0, t1, pred_vel, p.prey_lambda_,
                  lam_e, v_max)
    if kind == BOIDS:
        return boids(k, x, vel, ptr, idx, dist, member, gx, gy, p.prey_boids_r_sep,
                     p.prey_boids_r_nbr, p.prey_boids_w_sep, p.prey_boids_w_ali,
                     p.prey_boids_w_coh, p.prey_boids_a_max, p.sim_dt, v_max)
    hx, hy = heading(vel[k, 0], vel[k, 1], gx, gy, p.sim_v_eps)
    if kind == COUZIN:
        return couzin(k, x, vel, ptr, idx, dist, member, hx, hy, gx, gy, p.prey_couzin_r_r,
                      p.prey_couzin_r_o, p.prey_couzin_r_a, p.prey_couzin_alpha,
                      p.prey_couzin_theta, p.prey_couzin_sigma, xi, p.sim_dt, v_max)
    return vicsek(k, x, vel, ptr, idx, dist, member, hx, hy, gx, gy, p.prey_vicsek_r,
                  p.prey_vicsek_eta, xi, v_max)
