"""Diffusion estimation (MODEL.md §4.1-4.3, §5.2-5.3): ATC combination, LMS and q-LMS.

Adapt-then-combine (Cattivelli & Sayed 2010; Tu & Sayed 2011): every node ``k`` adapts
its estimate with its own measurement, ``psi_k = w_k + mu (q_k - w_k)``, then combines
its neighbours' ``psi_l`` with the weights ``a_lk`` of its neighbourhood ``N_k``
(``k`` included; the weights of each node sum to one):
``w_k <- sum_{l in N_k} a_lk psi_l``.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from .planar import find, unit

#: Combination rules, in the order of the schema's ``prey.weights``.
UNIFORM, METROPOLIS, RELATIVE_DEGREE = 0, 1, 2
#: Node-of-interest estimators, in the order of ``predators.estimator``.
Q_LMS, EQ3 = 0, 1


@njit(cache=True)
def weight(rule, n_k, n_l, total_k):
    """Combination weight ``a_lk`` of a link ``l != k`` (for ``l = k`` see
    :func:`self_weight`).

    ``n_k = |N_k|`` counts ``k`` itself; ``total_k = sum_{m in N_k} n_m``.
    ``UNIFORM``: ``1/n_k``; ``METROPOLIS``: ``1/max(n_k, n_l)``; ``RELATIVE_DEGREE``:
    ``n_l / total_k``.
    """
    if rule == UNIFORM:
        return 1.0 / n_k
    if rule == METROPOLIS:
        return 1.0 / max(n_k, n_l)
    return n_l / total_k


@njit(cache=True)
def self_weight(rule, n_k, total_k, others):
    """``a_kk``: for ``METROPOLIS`` ``1 - sum_{l != k} a_lk`` (``others``), else the rule
    at ``l = k``."""
    if rule == METROPOLIS:
        return 1.0 - others
    return weight(rule, n_k, n_k, total_k)


@njit(cache=True)
def network_weights(rule, member, ptr, idx, dist, radius, a):
    """The weights ``a_lk`` of a network given as neighbour lists (CSR, ``k`` included).

    Members ``k`` and ``l`` are linked when ``dist <= radius``; ``a[q]`` receives the
    weight of the pair ``q = (k, idx[q])``, zero for no link; a node outside the network
    keeps its own estimate (``a_kk = 1``).
    """
    N = member.shape[0]
    nk = np.zeros(N)
    for k in range(N):
        if member[k]:
            c = 0
            for q in range(ptr[k], ptr[k + 1]):
                if member[idx[q]] and dist[q] <= radius:
                    c += 1
            nk[k] = c
    tot = np.zeros(N)
    if rule == RELATIVE_DEGREE:
        for k in range(N):
            if member[k]:
                s = 0.0
                for q in range(ptr[k], ptr[k + 1]):
                    l = idx[q]
                    if member[l] and dist[q] <= radius:
                        s += nk[l]
                tot[k] = s
    for k in range(N):
        for q in range(ptr[k], ptr[k + 1]):
            a[q] = 0.0
        if not member[k]:
            for q in range(ptr[k], ptr[k + 1]):
                if idx[q] == k:
                    a[q] = 1.0
            continue
        s = 0.0
        qk = -1
        for q in range(ptr[k], ptr[k + 1]):
            l = idx[q]
            if l == k:
                qk = q
            elif member[l] and dist[q] <= radius:
                a[q] = weight(rule, nk[k], nk[l], tot[k])
                s += a[q]
        a[qk] = self_weight(rule, nk[k], tot[k], s)


@njit(cache=True)
def adapt(wx, wy, qx, qy, mu):
    """ATC adaptation ``psi = w + mu (q - w)`` (also the q-LMS update of the node of
    interest, with ``nu``)."""
    return wx + mu * (qx - wx), wy + mu * (qy - wy)


@njit(cache=True)
def focus(gx, gy, vx, vy, j0, j1, w):
    """The measurement of ``x^g`` (MODEL.md §5.2, docs/model.md §5.2 REVISED): the mean of
    the prey positions measured (``vx, vy[j0:j1]``) within ``w`` of the estimate ``x^g =
    (gx, gy)``; when none is, the mean of those within ``w`` of the one nearest it. A
    mean-shift step: when the school splits, ``x^g`` moves onto one of its parts, where
    the mean of all would lie between them, over none."""
    cx, cy, best = gx, gy, np.inf
    for j in range(j0, j1):
        d = (vx[j] - gx) ** 2 + (vy[j] - gy) ** 2
        if d < best:
            best, cx, cy = d, vx[j], vy[j]
    if best <= w * w:
        cx, cy = gx, gy
    sx, sy, n = 0.0, 0.0, 0
    for j in range(j0, j1):
        if (vx[j] - cx) ** 2 + (vy[j] - cy) ** 2 <= w * w:
            sx, sy, n = sx + vx[j], sy + vy[j], n + 1
    return sx / n, sy / n


@njit(cache=True)
def combine(ptr, idx, a, psi, k):
    """ATC combination ``sum_{l in N_k} a_lk psi_l`` of node ``k`` (ascending ``l``)."""
    s0, s1 = 0.0, 0.0
    for q in range(ptr[k], ptr[k + 1]):
        aq = a[q]
        if aq != 0.0:
            l = idx[q]
            s0 += aq * psi[l, 0]
            s1 += aq * psi[l, 1]
    return s0, s1


#: The measurements whose noise is held (:func:`held_noise`), each observer-target pair
#: by a key (:func:`held_key`): prey ``k`` measuring the food; prey ``l`` detecting
#: predator ``q``; predator ``q`` seeing prey ``n`` (x^g); predator ``q`` measuring its
#: node of interest ``n`` (distance, direction).
FOOD, THREAT, SIGHT, TARGET = 0, 1, 2, 3


@njit(cache=True)
def held_key(kind, N, P, observer, target):
    """The key of an observer-target pair of measurement ``kind``: the food's ``N``
    first, then the ``N * P`` detections, ``P * N`` sightings and ``P * N`` nodes of
    interest, each by observer, then target."""
    if kind == FOOD:
        return observer
    if kind == THREAT:
        return N + observer * P + target
    return N + (kind - 1) * N * P + observer * N + target


@njit(cache=True)
def noise_window(t, dt, hold):
    """The window of the measurement noise that holds the step at time ``t``: windows of
    ``hold`` seconds from t = 0, or one per step when ``hold`` is 0 (docs/model.md §5.4,
    "dt"). The half step keeps a step on a window's edge in the window it opens."""
    if hold <= 0.0:
        return int(math.floor(t / dt + 0.5))
    return int(math.floor((t + 0.5 * dt) / hold))


@njit(cache=True, inline="always")
def held_noise(old_key, old, new_key, new, m, key, window, e0, e1, e2):
    """The noise ``eps`` of the measurement ``key`` in ``window``: the one it held at the
    last step if that was in the same window, else the step's fresh normals ``(e0, e1,
    e2)``. ``old_key`` (ascending) and ``old`` (normals, window) list the last step's
    measurements; this one goes into entry ``m`` of this step's, ``new_key`` and ``new``
    (none if ``new_key`` is empty: the next step opens a window).

    Sensor noise with a correlation time of one window (``sim.noise_hold``) rather than
    a fresh draw every step: its effect on an estimate then depends on the time it acts,
    not on how many steps that time is cut into. A pair not measured at the last step
    starts afresh; with windows of one step every draw is fresh.
    """
    i = find(old_key, 0, old_key.shape[0], key)
    if i >= 0 and old[i, 3] == window:
        e0, e1, e2 = old[i, 0], old[i, 1], old[i, 2]
    if m < new_key.shape[0]:
        new_key[m] = key
        new[m, 0], new[m, 1], new[m, 2], new[m, 3] = e0, e1, e2, window
    return e0, e1, e2


@njit(cache=True)
def noisy_food(food_x, food_y, xk_x, xk_y, sqrt_kappa, e0, e1):
    """Prey ``k``'s measurement of the food ``q_k = w_o + sqrt(kappa) ||w_o - x_k|| eps``
    (MODEL.md §4.2: the noise grows with the distance), ``eps`` standard normal."""
    fx, fy = food_x - xk_x, food_y - xk_y
    sc = sqrt_kappa * math.sqrt(fx * fx + fy * fy)
    return food_x + sc * e0, food_y + sc * e1


@njit(cache=True)
def measure_target(px, py, tx, ty, sigma_d, sigma_u, e_d, e_ux, e_uy):
    """Predator's measurement of its node of interest (MODEL.md §5.3): the distance
    ``d = ||x_t - x^p|| + sigma_d eps`` and the direction ``u = u(u(x_t - x^p) + sigma_u
    eps)``."""
    dx, dy = tx - px, ty - py
    d = math.sqrt(dx * dx + dy * dy) + sigma_d * e_d
    ux, uy = unit(dx, dy)
    ux, uy = unit(ux + sigma_u * e_ux, uy + sigma_u * e_uy)
    return d, ux, uy


@njit(cache=True)
def lms_eq3(wx, wy, px, py, d, ux, uy, nu):
    """The paper's eq. (3): ``w <- w + nu u (d - u^T (w - x^p))``, a rank-one LMS step on
    the distance along the measured direction."""
    err = d - (ux * (wx - px) + uy * (wy - py))
    return wx + nu * (ux * err), wy + nu * (uy * err)


@njit(cache=True)
def node_of_interest(estimator, wx, wy, px, py, d, ux, uy, nu):
    """One LMS step of the node-of-interest estimate ``w_l`` (MODEL.md §5.3): ``Q_LMS``
    adapts toward the measured position ``q = x^p + d u``; ``EQ3`` is eq. (3)."""
    if estimator == Q_LMS:
        return adapt(wx, wy, px + d * ux, py + d * uy, nu)
    return lms_eq3(wx, wy, px, py, d, ux, uy, nu)


@njit(cache=True)
def gain(rate, dt):
    """The step size over ``dt`` of an estimate that moves toward its measurements at
    ``rate`` per second: ``1 - exp(-rate dt)`` (MODEL.md: step sizes are per second).

    The ATC step sizes ``mu``, ``nu`` and ``mu_g`` and the LMS step ``nu^p`` of eq. (3)
    are such rates: a smaller ``dt`` takes more, smaller steps to the same time constant
    ``1 / rate``, so it averages more measurements (accuracy) without changing how fast
    an estimate follows its target (the model). ``rate dt`` for small ``dt``; below 1 at
    any ``dt``, so no step overshoots.
    """
    return 1.0 - math.exp(-rate * dt)


@njit(cache=True)
def smooth_rate(vx, vy, dx, dy, dt, tau):
    """A rate estimated from a change ``(dx, dy)`` over ``dt``, smoothed with the time
    constant ``tau`` [s]: ``v <- v + a (d / dt - v)``, ``a = gain(1 / tau, dt)``, so that
    the smoothing means the same at any ``dt`` (the school's velocity as a predator
    sees it, from its ``x^g``; the node of interest's velocity ``v_w``)."""
    a = gain(1.0 / tau, dt)
    return vx + a * (dx / dt - vx), vy + a * (dy / dt - vy)
