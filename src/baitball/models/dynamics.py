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
def brake_reach(clearance, t_brake, v_max):
    """The distance within which :func:`brake` can hold a vehicle flying at ``v_max``:
    its ``clearance`` plus what it flies in ``t_brake``."""
    return clearance + t_brake * v_max


@njit(cache=True)
def brake(u1, x, y, theta, ox, oy, clearance, t_brake):
    """The forward input ``u1`` of the vehicle at ``(x, y)`` heading ``theta``, held so
    that it closes on another vehicle at ``(ox, oy)`` no faster than it would cover the
    gap beyond ``clearance`` in ``t_brake``: ``u1 cos(phi) <= (d - clearance) /
    t_brake``, ``d`` the distance and ``phi`` the angle from the heading to the other;
    unchanged heading away (docs/model.md §2, "No collisions"). Two vehicles that both
    brake, each over a step of at most ``t_brake / 2``, never come nearer than
    ``clearance`` head on."""
    dx, dy = ox - x, oy - y
    d = math.sqrt(dx * dx + dy * dy)
    closing = math.cos(theta) * dx + math.sin(theta) * dy  # d cos(phi)
    if closing <= 0.0:
        return u1
    return min(u1, max(d - clearance, 0.0) * d / (t_brake * closing))


@njit(cache=True)
def wall_brake(u1, x, y, theta, arena, t_brake):
    """The forward input ``u1`` held by the arena's edges as by :func:`brake` with no
    clearance: on each axis whose edge the heading points out across, ``u1 c <= (arena
    - |x|) / t_brake``, ``c`` the heading's outward part (docs/model.md §5.1, "The pod
    stays in the arena"). A vehicle on or beyond an edge flies no further out."""
    return _edge(_edge(u1, x, math.cos(theta), arena, t_brake), y, math.sin(theta), arena,
                 t_brake)


@njit(cache=True, inline="always")
def _edge(u1, x, c, arena, t_brake):
    # one axis of wall_brake: c the heading's part along it
    out = c if x > 0.0 else -c if x < 0.0 else abs(c)
    if out <= 0.0:
        return u1
    return min(u1, max(arena - abs(x), 0.0) / (t_brake * out))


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
