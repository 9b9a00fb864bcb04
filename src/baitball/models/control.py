"""Reference and trajectory-tracking controllers (MODEL.md §2-3).

A vehicle at pose ``(x, y, theta)`` tracks a reference unicycle at ``(x_r, y_r,
theta_r)`` moving with speed ``v_d`` and turn rate ``omega_d``. In the vehicle frame the
errors obey the paper's eq. (4)::

    theta_e' = omega_d - u2
    y_e'     = v_d sin(theta_e) - u2 x_e
    x_e'     = v_d cos(theta_e) + u2 y_e - u1

Three laws map the errors to unsaturated inputs ``(u1, u2)``, each with its Lyapunov
function: the paper's backstepping law (eqs. 5, 6, 10), Kanayama et al. (1990) and
Jiang & Nijmeijer (1997) / Samson.

The reference of a vehicle in the swarm (MODEL.md §2 REVISED) is a virtual leader that
integrates the navigation command ``v``: it moves with ``v`` at the command's heading
``theta_d`` (:func:`command_heading`), fed forward with the command's smoothed turn rate
``omega_d`` (:func:`command_rate`), and is held within ``lead_max`` of its vehicle
(:func:`leash`).

Known defects of the paper's law, checked numerically:

* ``psi = v_d sin(theta_e)/u2 + u2 y_e`` (eq. 10) divides by ``u2 = k1 theta_e +
  omega_d``, which crosses zero whenever ``theta_e`` and ``omega_d`` have opposite signs
  and ``|k1 theta_e| > |omega_d|``; ``1/u2`` is replaced by ``u2/(u2^2 + eps^2)``
  (``eps = 0`` is the exact law, which returns 0 at ``u2 = 0``).
* With ``omega_d = 0`` and ``theta_e = 0`` the lateral error freezes.
* Eq. (12) should read ``xi = z - psi'``, and eq. (13) drops terms of ``psi'``; the proof
  that ``V2`` decreases holds only once ``theta_e = 0``. Only ``V0 = theta_e^2/2`` is
  guaranteed to decrease.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Callable

from numba import njit

from .estimation import gain
from .planar import sinc, wrap

#: Tracking laws, in the order of the schema's ``controller.kind``.
PAPER, KANAYAMA, JIANG_NIJMEIJER = 0, 1, 2


@njit(cache=True)
def tracking_error(x, y, theta, x_r, y_r, theta_r):
    """Vehicle-frame error (MODEL.md §3).

    ``x_e = cos(theta)(x_r - x) + sin(theta)(y_r - y)``,
    ``y_e = -sin(theta)(x_r - x) + cos(theta)(y_r - y)``,
    ``theta_e = wrap(theta_r - theta)``.
    """
    c, s = math.cos(theta), math.sin(theta)
    dx, dy = x_r - x, y_r - y
    return c * dx + s * dy, -s * dx + c * dy, wrap(theta_r - theta)


@njit(cache=True)
def _paper_terms(x_e, y_e, theta_e, v_d, omega_d, k1, eps):
    u2 = k1 * theta_e + omega_d                            # eq. 5
    den = u2 * u2 + eps * eps
    inv = u2 / den if den > 0.0 else 0.0                   # 1/u2, regularised
    psi = v_d * math.sin(theta_e) * inv + u2 * y_e         # eq. 10
    return u2, x_e - psi


@njit(cache=True)
def paper(x_e, y_e, theta_e, v_d, omega_d, k1, k2, eps):
    """The paper's backstepping law, eqs. (5), (6), (10).

    Parameters
    ----------
    x_e, y_e, theta_e : float
        Vehicle-frame errors.
    v_d, omega_d : float
        Reference speed and turn rate.
    k1, k2 : float
        Heading gain ``k1`` (eq. 5) and backstepping gain ``k2`` on ``chi`` (eq. 6).
    eps : float
        Regularisation of ``1/u2``: ``u2/(u2^2 + eps^2)``.

    Returns
    -------
    u1, u2 : float
        ``u2 = k1 theta_e + omega_d``; ``psi = v_d sin(theta_e)/u2 + u2 y_e``;
        ``chi = x_e - psi``; ``u1 = v_d cos(theta_e) - v_d u2 sin(theta_e) + u2^2 x_e
        + k2 chi``.
    """
    u2, chi = _paper_terms(x_e, y_e, theta_e, v_d, omega_d, k1, eps)
    u1 = v_d * math.cos(theta_e) - v_d * u2 * math.sin(theta_e) + u2 * u2 * x_e + k2 * chi
    return u1, u2


@njit(cache=True)
def kanayama(x_e, y_e, theta_e, v_d, omega_d, kx, ky, kth):
    """Kanayama et al. (1990): ``u1 = v_d cos(theta_e) + K_x x_e``,
    ``u2 = omega_d + v_d (K_y y_e + K_theta sin(theta_e))``."""
    u1 = v_d * math.cos(theta_e) + kx * x_e
    u2 = omega_d + v_d * (ky * y_e + kth * math.sin(theta_e))
    return u1, u2


@njit(cache=True)
def jiang_nijmeijer(x_e, y_e, theta_e, v_d, omega_d, c1, gamma, c2):
    """Jiang & Nijmeijer (1997) / Samson: ``u1 = v_d cos(theta_e) + c1 x_e``,
    ``u2 = omega_d + gamma v_d y_e sinc(theta_e) + c2 theta_e``."""
    u1 = v_d * math.cos(theta_e) + c1 * x_e
    u2 = omega_d + gamma * v_d * y_e * sinc(theta_e) + c2 * theta_e
    return u1, u2


@njit(cache=True)
def law(kind, g1, g2, g3, x_e, y_e, theta_e, v_d, omega_d):
    """The law ``kind`` (``PAPER``, ``KANAYAMA``, ``JIANG_NIJMEIJER``) with its three
    gains in the schema's order."""
    if kind == JIANG_NIJMEIJER:
        return jiang_nijmeijer(x_e, y_e, theta_e, v_d, omega_d, g1, g2, g3)
    if kind == KANAYAMA:
        return kanayama(x_e, y_e, theta_e, v_d, omega_d, g1, g2, g3)
    return paper(x_e, y_e, theta_e, v_d, omega_d, g1, g2, g3)


@njit(cache=True)
def lyapunov_paper(x_e, y_e, theta_e, v_d, omega_d, k1, k2, eps):
    """``V0 + V2 = theta_e^2/2 + y_e^2/2 + chi^2/2`` of the paper (``k2`` does not enter).

    Because of the eq. (12)/(13) errata only ``V0`` is guaranteed non-increasing."""
    _, chi = _paper_terms(x_e, y_e, theta_e, v_d, omega_d, k1, eps)
    return 0.5 * (theta_e ** 2 + y_e ** 2 + chi ** 2)


@njit(cache=True)
def lyapunov_kanayama(x_e, y_e, theta_e, v_d, omega_d, kx, ky, kth):
    """``(x_e^2 + y_e^2)/2 + (1 - cos(theta_e))/K_y``; along eq. (4) under
    :func:`kanayama`, ``V' = -K_x x_e^2 - v_d (K_theta/K_y) sin^2(theta_e) <= 0``."""
    return 0.5 * (x_e ** 2 + y_e ** 2) + (1.0 - math.cos(theta_e)) / ky


@njit(cache=True)
def lyapunov_jiang_nijmeijer(x_e, y_e, theta_e, v_d, omega_d, c1, gamma, c2):
    """``(x_e^2 + y_e^2)/2 + theta_e^2/(2 gamma)``; along eq. (4) under
    :func:`jiang_nijmeijer`, ``V' = -c1 x_e^2 - (c2/gamma) theta_e^2 <= 0``."""
    return 0.5 * (x_e ** 2 + y_e ** 2) + theta_e ** 2 / (2.0 * gamma)


@njit(cache=True)
def command_heading(v_d, heading, theta_prev, v_eps):
    """``theta_d = atan2(v)`` of the navigation command (``heading``), wrapped to
    ``[-pi, pi)``; below ``v_eps`` the command has no direction and ``theta_prev``, the
    last one, is held (MODEL.md §2)."""
    return wrap(heading) if not v_d < v_eps else theta_prev


@njit(cache=True)
def command_rate(omega_prev, theta_d, theta_prev, dt, tau):
    """``omega_d``, the turn rate of the command: the wrapped change of its heading over
    ``dt`` (the short way round), smoothed with the time constant ``tau`` [s]:
    ``omega_d <- omega_d + a (wrap(theta_d - theta_prev) / dt - omega_d)``,
    ``a = gain(1 / tau, dt) = 1 - exp(-dt / tau)``.

    Smoothed in seconds, not per step: the command carries the estimators' noise, and
    its raw difference quotient grows as ``dt`` shrinks; the smoothed rate does not, and a
    turn of the command is fed forward whole, spread over ``tau`` (MODEL.md §2 REVISED).
    """
    a = gain(1.0 / tau, dt)
    return omega_prev + a * (wrap(theta_d - theta_prev) / dt - omega_prev)


@njit(cache=True)
def leash(x_r, y_r, x, y, lead_max):
    """The reference's position held within ``lead_max`` of the vehicle at ``(x, y)``:
    moved onto that circle along the line to the vehicle when farther (MODEL.md §2: the
    lead of the virtual leader is bounded, so a vehicle that falls behind, at a turn or
    against its speed limit, is not asked to make up an ever longer gap)."""
    dx, dy = x_r - x, y_r - y
    d = math.sqrt(dx * dx + dy * dy)
    if d <= lead_max:
        return x_r, y_r
    s = lead_max / d
    return x + s * dx, y + s * dy


@dataclass(frozen=True)
class Controller:
    """A tracking law with its Lyapunov function and its gains' names, in order."""

    law: Callable
    lyapunov: Callable
    gains: tuple


CONTROLLERS = {
    "paper": Controller(paper, lyapunov_paper, ("k1", "k2", "eps")),
    "kanayama": Controller(kanayama, lyapunov_kanayama, ("kx", "ky", "kth")),
    "jiang-nijmeijer": Controller(jiang_nijmeijer, lyapunov_jiang_nijmeijer,
                                  ("c1", "gamma", "c2")),
}
