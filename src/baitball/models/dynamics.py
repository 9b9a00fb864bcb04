"""Unicycle kinematics (MODEL.md §1): input limits and integration over a sub-step.

``x' = u1 cos(theta)``, ``y' = u1 sin(theta)``, ``theta' = u2`` with
``0 <= u1 <= v_max`` and ``|u2| <= omega_max``; the inputs are held over each sub-step
``h``, so the exact solution is an arc (``ARC``); ``RK4`` is the classical fourth-order
scheme, a second integrator to check the first against.
"""

from __future__ import annotations

import math

from numba import njit, vectorize

from .planar import sinc, wrap

#: Vehicle models, in the order of the schema's ``sim.mode``.
POINT_MASS, UNICYCLE = 0, 1
#: Integrators, in the order of the schema's ``vehicle.integrator``.
ARC, RK4 = 0, 1
METHODS = ("arc", "rk4")


@njit(cache=True)
def substeps(dt, h):
    """Controller sub-steps in a navigation step: ``ceil(dt / h)`` (at least one), so
    that each lasts at most ``h`` seconds whatever ``dt`` (MODEL.md §2 REVISED: a fixed
    duration in seconds, not a count per step). A ratio within 1e-9 of an integer counts
    as that integer (0.1 / 0.01 is 10.000000000000002)."""
    return max(1, int(math.ceil(dt / h - 1e-9)))


@vectorize(["float64(float64, float64)"], cache=True)
def command_max(margin, v_max):
    """The navigation's speed limit, ``v_max / vehicle.u1_margin``: a vehicle's forward
    speed saturates at its group's ``v_max`` (``u1 <= v_max``), and the commands leave
    the tracking law the headroom ``u1_margin`` above them to close a gap (docs/model.md
    §2, "Speed limits"). A ufunc: the kernel calls it on one vehicle, the engine on the
    external commands' arrays."""
    return v_max / margin


@njit(cache=True)
def saturate(u1, u2, u1_max, omega_max):
    """The inputs clipped to the vehicle: ``u1`` to ``[0, u1_max]`` (no reversing),
    ``u2`` to ``[-omega_max, omega_max]``."""
    return min(max(u1, 0.0), u1_max), min(max(u2, -omega_max), omega_max)


@njit(cache=True)
def arc(x, y, theta, u1, u2, h):
    """Exact pose after ``h`` with constant ``(u1, u2)``: a chord of length
    ``u1 h sinc(u2 h / 2)`` at the mid-heading ``theta + u2 h / 2`` (a straight line
    for ``u2 = 0``); the heading wrapped to ``[-pi, pi)``."""
    half = 0.5 * u2 * h
    chord = u1 * h * sinc(half)
    phi = theta + half
    return x + chord * math.cos(phi), y + chord * math.sin(phi), wrap(theta + u2 * h)


@njit(cache=True)
def rk4(x, y, theta, u1, u2, h):
    """Classical RK4 step of the unicycle with constant ``(u1, u2)`` over ``h``."""
    k1x, k1y = u1 * math.cos(theta), u1 * math.sin(theta)
    t2 = theta + 0.5 * h * u2
    k2x, k2y = u1 * math.cos(t2), u1 * math.sin(t2)
    k3x, k3y = k2x, k2y
    t4 = theta + h * u2
    k4x, k4y = u1 * math.cos(t4), u1 * math.sin(t4)
    c = h / 6.0
    dx = c * (k1x + 2.0 * k2x + 2.0 * k3x + k4x)
    dy = c * (k1y + 2.0 * k2y + 2.0 * k3y + k4y)
    dth = c * (u2 + 2.0 * u2 + 2.0 * u2 + u2)
    return x + dx, y + dy, wrap(theta + dth)


@njit(cache=True)
def integrate(method, x, y, theta, u1, u2, h):
    """Pose after ``h`` by ``method`` (``ARC`` or ``RK4``)."""
    if method == ARC:
        return arc(x, y, theta, u1, u2, h)
    return rk4(x, y, theta, u1, u2, h)
