"""Unicycle kinematics of every agent (MODEL.md section 1, paper section II).

Each vehicle has pose ``(x, y, theta)`` and inputs ``u1`` (forward speed) and
``u2`` (turn rate)::

    x' = u1 cos(theta),   y' = u1 sin(theta),   theta' = u2

with ``0 <= u1 <= u1_max`` and ``|u2| <= omega_max``.

Every function is pure numpy and broadcasts over any leading shape, e.g.
``(batch, agents)``: positions have shape ``(..., 2)``, headings and inputs
shape ``(...)``.
"""

from __future__ import annotations

import numpy as np

__all__ = ["wrap", "saturate", "integrate", "METHODS"]

METHODS = ("arc", "rk4")

_TWO_PI = 2.0 * np.pi


def wrap(angle):
    """Wrap angles to the half-open interval ``[-pi, pi)``.

    Parameters
    ----------
    angle : array_like
        Angles in radians, any shape.

    Returns
    -------
    numpy.ndarray
        ``angle`` shifted by a multiple of ``2 pi`` into ``[-pi, pi)``.
    """
    a = np.asarray(angle, dtype=float)
    w = np.remainder(a + np.pi, _TWO_PI) - np.pi
    # remainder of a tiny negative number rounds up to exactly 2 pi, which
    # would give +pi; fold it back so the interval stays half-open.
    w = np.where(w >= np.pi, w - _TWO_PI, w)
    # angles already in range are returned as they are: (a + pi) - pi rounds, so
    # without this a held heading would drift by an ulp at every wrap
    return np.where((a >= -np.pi) & (a < np.pi), a, w)


def saturate(u1, u2, u1_max, omega_max):
    """Clip the unicycle inputs to the vehicle's limits.

    Parameters
    ----------
    u1 : array_like
        Forward speed command ``u1``.
    u2 : array_like
        Turn rate command ``u2`` (rad/s).
    u1_max : float or array_like
        Maximum forward speed; the vehicle cannot reverse, so ``u1 >= 0``.
    omega_max : float or array_like
        Maximum turn rate magnitude.

    Returns
    -------
    u1 : numpy.ndarray
        ``u1`` clipped to ``[0, u1_max]``.
    u2 : numpy.ndarray
        ``u2`` clipped to ``[-omega_max, omega_max]``.
    """
    u1 = np.clip(np.asarray(u1, dtype=float), 0.0, u1_max)
    omega_max = np.asarray(omega_max, dtype=float)
    u2 = np.clip(np.asarray(u2, dtype=float), -omega_max, omega_max)
    return u1, u2


def _arc(pos, theta, u1, u2, h):
    # Exact flow for constant inputs: the chord of the arc has length
    # u1 h sinc(u2 h / 2) and points along the mean heading theta + u2 h / 2.
    # This form has no 1/u2, so it is exact and smooth through u2 = 0
    # (straight line) where the textbook (u1/u2)(sin - sin) form cancels.
    half = 0.5 * u2 * h
    chord = u1 * h * np.sinc(half / np.pi)  # np.sinc(x) = sin(pi x)/(pi x)
    phi = theta + half
    step = np.stack((chord * np.cos(phi), chord * np.sin(phi)), axis=-1)
    return pos + step, theta + u2 * h


def _rk4(pos, theta, u1, u2, h):
    def f(th):
        return u1 * np.cos(th), u1 * np.sin(th), u2

    x, y = pos[..., 0], pos[..., 1]
    k1 = f(theta)
    k2 = f(theta + 0.5 * h * k1[2])
    k3 = f(theta + 0.5 * h * k2[2])
    k4 = f(theta + h * k3[2])
    dx, dy, dth = (
        (h / 6.0) * (a + 2.0 * b + 2.0 * c + d) for a, b, c, d in zip(k1, k2, k3, k4)
    )
    return np.stack((x + dx, y + dy), axis=-1), theta + dth


def integrate(pos, theta, u1, u2, h, method="arc"):
    """Advance unicycles over a step ``h`` with inputs held constant.

    Parameters
    ----------
    pos : array_like, shape (..., 2)
        Positions ``(x, y)``.
    theta : array_like, shape (...)
        Headings ``theta`` (rad).
    u1, u2 : array_like, shape (...)
        Forward speed ``u1`` and turn rate ``u2``, held over the step
        (zero-order hold).
    h : float
        Step length (s). Arrays broadcastable to ``theta`` also work.
    method : {"arc", "rk4"}
        ``"arc"``: exact solution for constant inputs (an arc of a circle of
        radius ``u1/u2``, a straight line at ``u2 = 0``). ``"rk4"``: classic
        fourth-order Runge-Kutta on the three kinematic ODEs.

    Returns
    -------
    pos_new : numpy.ndarray, shape (..., 2)
        Positions after the step.
    theta_new : numpy.ndarray, shape (...)
        Headings after the step, wrapped to ``[-pi, pi)``.

    Notes
    -----
    Finite inputs always give finite outputs: neither method divides by
    ``u2``.
    """
    pos = np.asarray(pos, dtype=float)
    theta, u1, u2, h, _ = np.broadcast_arrays(
        np.asarray(theta, dtype=float),
        np.asarray(u1, dtype=float),
        np.asarray(u2, dtype=float),
        np.asarray(h, dtype=float),
        pos[..., 0],
    )
    pos = np.broadcast_to(pos, theta.shape + (2,))
    if method == "arc":
        new_pos, new_theta = _arc(pos, theta, u1, u2, h)
    elif method == "rk4":
        new_pos, new_theta = _rk4(pos, theta, u1, u2, h)
    else:
        raise ValueError(f"unknown integration method {method!r}; expected one of {METHODS}")
    return new_pos, wrap(new_theta)
