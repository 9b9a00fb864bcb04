"""Kills, escapes and the end of an episode (MODEL.md §4.7)."""

from __future__ import annotations

import numpy as np
from numba import njit, vectorize

from .planar import TINY, norm
from .spacing import school_radius

#: Episode ends, as ``State.end_reason`` holds them.
RUNNING, RESOLVED, T_MAX = 0, 1, 2
END_REASONS = ("running", "resolved", "t_max")


@vectorize(["boolean(boolean, boolean)"], cache=True)
def in_play(alive, escaped):
    """A prey is in play while it is alive and in the arena (MODEL.md §4.7): only such
    prey are hunted, killed, or keep the hunt going. A ufunc: the kernels call it on one
    prey, numpy on a batch's arrays (``in_play(st.alive, st.escaped)``)."""
    return alive and not escaped


@njit(cache=True)
def first_kills(cptr, cn, kd, best, who):
    """For each prey the least distance to a predator along the step and that predator
    (the first on ties): the candidates of predator ``p`` are ``cn[cptr[p]:cptr[p+1]]``
    at distances ``kd``; ``best``/``who`` come in as inf and 0."""
    for p in range(cptr.shape[0] - 1):
        for j in range(cptr[p], cptr[p + 1]):
            n = cn[j]
            if kd[j] < best[n]:
                best[n] = kd[j]
                who[n] = p


@njit(cache=True)
def killed(active, least_distance, r_kill):
    """A prey in play is killed when a predator came within ``r_kill`` during the step."""
    return active and least_distance <= r_kill


@njit(cache=True)
def outside(x, y, arena):
    """Outside the square ``[-arena, arena]^2``: a prey there has escaped."""
    return abs(x) > arena or abs(y) > arena


@njit(cache=True)
def clock(steps, dt):
    """Time after ``steps`` steps, ``round(steps dt, 10)``: no drift from summing dt."""
    return np.rint(steps * dt * 1e10) / 1e10


@vectorize(["boolean(float64, float64, float64, float64, float64)"], cache=True)
def at(x, y, tx, ty, tol):
    """Within ``tol`` of ``(tx, ty)`` (a predator home, a survivor at the food). A ufunc,
    as :func:`in_play`: the end of an episode (:func:`end_reason`) and the reasons it has
    not ended (``metrics.unresolved``) read the same rule."""
    return norm(x - tx, y - ty) <= tol


@njit(cache=True)
def hunt_on(any_active, t, t_hunt):
    """The hunt is on at time ``t`` while some prey is in play and the pod has hunted
    less than ``t_hunt`` (docs/model.md §4.7, "a hunt that ends"): a pod too small for
    its school goes home after ``t_hunt``, and the prey still in play are survivors."""
    return any_active and t < t_hunt - TINY


@njit(cache=True)
def end_reason(hunting, home_ok, food_ok, t, t_max):
    """``RESOLVED`` once the hunt is over (:func:`hunt_on`), every predator is home and
    every survivor at the food; ``T_MAX`` at the time limit; else ``RUNNING``."""
    if not hunting and home_ok and food_ok:
        return RESOLVED
    if t >= t_max - TINY:
        return T_MAX
    return RUNNING


@njit(cache=True)
def food_reach(n, r, food_tol):
    """How near the food the ``n`` survivors must each be to be at it (MODEL.md §4.7,
    docs/model.md §4.7 REVISED): ``food_tol``, or for a school too large to fit in it,
    its own radius ``R(n)`` (:func:`~.spacing.school_radius`, at spacing ``r``) plus
    ``r / 2``; 32 survivors 1 m apart cannot all come within 1.5 m of one point."""
    return max(food_tol, school_radius(n, r) + 0.5 * r)
