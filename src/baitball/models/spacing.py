"""Spacing (paper eq. 2) and separation: how the agents of one team keep their distances.

The same two terms for the prey (MODEL.md §4.4) and the predators (§5.1), with each
team's radii; neighbours come as lists (CSR ``ptr, idx`` with the distances ``dist``,
ascending neighbour index, ``k`` included), whichever way the engine found them.
"""

from __future__ import annotations

import math

from numba import njit

from .planar import tie_direction


@njit(cache=True)
def spacing_separation(k, x, ptr, idx, dist, member, rest, r_link, r_sep):
    """Spacing ``delta_k`` (eq. 2) and separation ``s_k`` of agent ``k``.

    ``delta_k = 1/(|N_k| - 1) sum_{l in N_k, l != k} (||x_l - x_k|| - rest)
    u(x_l - x_k)`` over the members within ``r_link`` (zero when alone): a spring of rest
    length ``rest`` (prey: ``r`` within ``r_c``; predators: ``r_p`` within ``r_p``).
    ``s_k = -sum_{||x_l - x_k|| < r_sep} (r_sep - ||x_l - x_k||) u(x_l - x_k)`` over every
    listed agent, summed, not averaged (MODEL.md §4.4 DECISION: averaging dilutes close
    repulsion); coincident agents are pushed apart along :func:`~.planar.tie_direction`.

    Returns
    -------
    dx, dy, sx, sy : float
        ``delta_k`` and ``s_k``.
    """
    sx, sy, tx, ty = 0.0, 0.0, 0.0, 0.0
    cnt = 0
    for q in range(ptr[k], ptr[k + 1]):
        l = idx[q]
        if l == k:
            continue
        d = dist[q]
        ex, ey = x[l, 0] - x[k, 0], x[l, 1] - x[k, 1]
        ux, uy = (ex / d, ey / d) if d > 0 else (0.0, 0.0)
        if d < r_sep:
            vx, vy = tie_direction(k, l) if d == 0 else (ux, uy)
            sx += (r_sep - d) * vx
            sy += (r_sep - d) * vy
        if member[k] and member[l] and d <= r_link:
            tx += (d - rest) * ux
            ty += (d - rest) * uy
            cnt += 1
    if cnt > 0:
        tx, ty = tx / cnt, ty / cnt
    else:
        tx, ty = 0.0, 0.0
    return tx, ty, -sx, -sy


@njit(cache=True)
def clearance(xk, yk, xs, r_sep):
    """The separation of an agent at ``(xk, yk)`` from another team's agents at the rows
    of ``xs``, the term ``s_k`` of :func:`spacing_separation` over them: ``-sum_{d <
    r_sep} (r_sep - d) u(x_l - x_k)``, ``d = ||x_l - x_k||``. The survivors flying back
    keep it from the predators at home (docs/model.md §4.7)."""
    sx, sy = 0.0, 0.0
    for l in range(xs.shape[0]):
        ex, ey = xs[l, 0] - xk, xs[l, 1] - yk
        d = (ex * ex + ey * ey) ** 0.5
        if d < r_sep:
            ux, uy = (ex / d, ey / d) if d > 0 else tie_direction(0, 1)
            sx += (r_sep - d) * ux
            sy += (r_sep - d) * uy
    return -sx, -sy


@njit("float64(float64, float64)", cache=True)  # one signature, whatever counts it gets
def school_radius(n, r):
    """``R = r sqrt(n sqrt(3) / (2 pi))``, the radius of a disc that holds ``n`` agents
    at their spacing ``r`` packed hexagonally (``sqrt(3) r^2 / 2`` each): 2.1 m for the
    paper's 16 prey at ``r = 1``, the "school of radius ~2.1" of MODEL.md §5.5. The
    school's own size, which the trap's outlier and the survivors at the food are
    measured by (docs/model.md §4.7, §5.5)."""
    return r * math.sqrt(n * math.sqrt(3.0) / (2.0 * math.pi))
