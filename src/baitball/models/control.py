"""Reference generation and trajectory-tracking controllers (MODEL.md sections 2-3).

A vehicle at pose ``(x, y, theta)`` tracks a reference unicycle at pose
``(x_r, y_r, theta_r)`` moving with speed ``v_d`` and turn rate ``omega_d``.
In the vehicle frame the errors ``(x_e, y_e, theta_e)`` obey the paper's
eq. (4)::

    theta_e' = omega_d - u2
    y_e'     = v_d sin(theta_e) - u2 x_e
    x_e'     = v_d cos(theta_e) + u2 y_e - u1

Three laws map the errors to unsaturated inputs ``(u1, u2)``:

``paper``
    The backstepping law of the paper, eqs. (5), (6) and (10), with gains
    ``k1``, ``k2``.
``kanayama``
    Kanayama et al. (1990).
``jiang-nijmeijer``
    Jiang & Nijmeijer (1997) / Samson.

Each has a Lyapunov function (see :data:`CONTROLLERS`).

Known defects of the paper's law, checked numerically:

* ``psi = v_d sin(theta_e)/u2 + u2 y_e`` (eq. 10) divides by
  ``u2 = k1 theta_e + omega_d``, which crosses zero whenever
  ``theta_e`` and ``omega_d`` have opposite signs and ``|k1 theta_e| > |omega_d|``;
  from ``theta_e(0) = -1`` on the paper's test case ``u2`` crosses zero at
  ``t = ln(1.6)/0.8`` and ``|u1|`` is unbounded there (the error ODE cannot
  be continued past it).
  Here ``1/u2`` is replaced by ``u2/(u2^2 + eps^2)`` (``eps = 0`` is the
  exact law).
* With ``omega_d = 0`` and ``theta_e = 0`` the lateral error freezes:
  ``y_e' = -u2 x_e`` with ``u2 -> 0``.
* Eq. (12) should read ``xi = z - psi'`` (it prints ``chi``), and eq. (13),
  ``psi' = u2 y_e'``, drops the terms from ``u2'`` and from the derivative of
  ``v_d sin(theta_e)/u2``; the proof that ``V2`` decreases holds only once
  ``theta_e = 0``. Only ``V0 = theta_e^2/2`` is guaranteed to decrease.
"""

from __future__ import annotations

import inspect
from dataclasses import dataclass
from typing import Callable

import numpy as np

from .dynamics import integrate, wrap

__all__ = [
    "tracking_error",
    "reference_from_velocity",
    "reference_pose",
    "paper",
    "kanayama",
    "jiang_nijmeijer",
    "lyapunov_paper",
    "lyapunov_kanayama",
    "lyapunov_jiang_nijmeijer",
    "Controller",
    "CONTROLLERS",
]


# ---------------------------------------------------------------------------
# errors and reference


def tracking_error(pos, theta, pos_r, theta_r):
    """Tracking error in the vehicle frame (MODEL.md section 3).

    Parameters
    ----------
    pos : array_like, shape (..., 2)
        Vehicle position ``(x, y)``.
    theta : array_like, shape (...)
        Vehicle heading ``theta``.
    pos_r : array_like, shape (..., 2)
        Reference position ``(x_r, y_r)``.
    theta_r : array_like, shape (...)
        Reference heading ``theta_r``.

    Returns
    -------
    x_e, y_e, theta_e : numpy.ndarray, shape (...)
        ``x_e = cos(theta)(x_r - x) + sin(theta)(y_r - y)``,
        ``y_e = -sin(theta)(x_r - x) + cos(theta)(y_r - y)``,
        ``theta_e = wrap(theta_r - theta)`` in ``[-pi, pi)``.
    """
    d = np.asarray(pos_r, dtype=float) - np.asarray(pos, dtype=float)
    theta = np.asarray(theta, dtype=float)
    c, s = np.cos(theta), np.sin(theta)
    dx, dy = d[..., 0], d[..., 1]
    x_e = c * dx + s * dy
    y_e = -s * dx + c * dy
    theta_e = wrap(np.asarray(theta_r, dtype=float) - theta)
    return x_e, y_e, theta_e


def reference_from_velocity(v, theta_d_prev, dt, eps):
    """Reference speed, heading and turn rate from a desired velocity (MODEL.md section 2).

    Parameters
    ----------
    v : array_like, shape (..., 2)
        Desired velocity from the navigation layer.
    theta_d_prev : array_like, shape (...)
        Reference heading ``theta_d`` of the previous navigation step.
    dt : float
        Navigation step (s).
    eps : float
        Speed below which the direction of ``v`` is meaningless and the
        heading is held.

    Returns
    -------
    v_d : numpy.ndarray, shape (...)
        ``||v||``.
    theta_d : numpy.ndarray, shape (...)
        ``atan2(v_y, v_x)``, or ``theta_d_prev`` where ``v_d < eps``; wrapped
        to ``[-pi, pi)``.
    omega_d : numpy.ndarray, shape (...)
        ``wrap(theta_d - theta_d_prev) / dt``: the short way round, so a
        heading crossing ``+-pi`` does not produce a ``2 pi / dt`` spike.
    """
    v = np.asarray(v, dtype=float)
    theta_d_prev = np.asarray(theta_d_prev, dtype=float)
    v_d = np.hypot(v[..., 0], v[..., 1])
    heading = np.arctan2(v[..., 1], v[..., 0])
    theta_d = wrap(np.where(v_d < eps, theta_d_prev, heading))
    omega_d = wrap(theta_d - theta_d_prev) / dt
    return v_d, theta_d, omega_d


def reference_pose(pos0, theta_d, v_d, omega_d, s):
    """Pose of the re-anchored reference unicycle after time ``s`` (MODEL.md section 2).

    The reference starts at ``pos0`` (the vehicle's position at the start of
    the navigation step) with heading ``theta_d`` and moves with constant
    ``(v_d, omega_d)``; its pose is the exact arc.

    Parameters
    ----------
    pos0 : array_like, shape (..., 2)
        Anchor position.
    theta_d : array_like, shape (...)
        Reference heading at ``s = 0``.
    v_d, omega_d : array_like, shape (...)
        Reference speed and turn rate.
    s : float
        Time since the anchor (s).

    Returns
    -------
    pos_r : numpy.ndarray, shape (..., 2)
        Reference position ``(x_r, y_r)``.
    theta_r : numpy.ndarray, shape (...)
        Reference heading ``theta_r``, wrapped.
    """
    return integrate(pos0, theta_d, v_d, omega_d, s, method="arc")


# ---------------------------------------------------------------------------
# control laws


def _inv(u, eps):
    # u/(u^2 + eps^2): 1/u for eps = 0, bounded by 1/(2 eps) otherwise.
    # The exact law (eps = 0) at u = 0 returns 0 rather than NaN/inf.
    denom = u * u + eps * eps
    ok = denom > 0.0
    return np.where(ok, u / np.where(ok, denom, 1.0), 0.0)


def _same_shape(u1, u2):
    # u2 may not depend on every argument (e.g. a scalar omega_d); give both
    # inputs the full broadcast shape so callers can index them alike.
    u1, u2 = np.broadcast_arrays(u1, u2)
    return u1.copy(), u2.copy()


def _sinc(x):
    # sin(x)/x with sinc(0) = 1; numpy's sinc is normalised by pi.
    return np.sinc(np.asarray(x, dtype=float) / np.pi)


def _paper_terms(x_e, y_e, theta_e, v_d, omega_d, k1, eps):
    u2 = k1 * theta_e + omega_d  # eq. 5
    psi = v_d * np.sin(theta_e) * _inv(u2, eps) + u2 * y_e  # eq. 10
    chi = x_e - psi
    return u2, chi


def paper(x_e, y_e, theta_e, v_d, omega_d, k1=0.8, k2=0.5, eps=0.05):
    """Backstepping law of the paper, eqs. (5), (6), (10).

    Parameters
    ----------
    x_e, y_e, theta_e : array_like
        Vehicle-frame tracking errors.
    v_d, omega_d : array_like
        Reference speed and turn rate.
    k1 : float
        Heading gain of eq. (5), ``k1 > 0``.
    k2 : float
        Backstepping gain on ``chi`` in eq. (6), ``k2 > 0``.
    eps : float
        Regularisation of ``1/u2`` in eq. (10): ``u2/(u2^2 + eps^2)``.
        ``eps = 0`` is the paper's exact (singular) law.

    Returns
    -------
    u1, u2 : numpy.ndarray
        Unsaturated inputs::

            u2  = k1 theta_e + omega_d                              (5)
            psi = v_d sin(theta_e) / u2 + u2 y_e                    (10)
            chi = x_e - psi
            u1  = v_d cos(theta_e) - v_d u2 sin(theta_e)
                  + u2^2 x_e + k2 chi                               (6)
    """
    x_e, y_e, theta_e, v_d = (np.asarray(a, dtype=float) for a in (x_e, y_e, theta_e, v_d))
    u2, chi = _paper_terms(x_e, y_e, theta_e, v_d, omega_d, k1, eps)
    u1 = v_d * np.cos(theta_e) - v_d * u2 * np.sin(theta_e) + u2 * u2 * x_e + k2 * chi
    return _same_shape(u1, u2)


def kanayama(x_e, y_e, theta_e, v_d, omega_d, kx=1.0, ky=2.0, kth=2.0):
    """Kanayama et al. (1990) tracking law.

    Parameters
    ----------
    x_e, y_e, theta_e : array_like
        Vehicle-frame tracking errors.
    v_d, omega_d : array_like
        Reference speed and turn rate.
    kx, ky, kth : float
        Positive gains.

    Returns
    -------
    u1, u2 : numpy.ndarray
        ``u1 = v_d cos(theta_e) + kx x_e``,
        ``u2 = omega_d + v_d (ky y_e + kth sin(theta_e))``.
    """
    x_e, y_e, theta_e, v_d = (np.asarray(a, dtype=float) for a in (x_e, y_e, theta_e, v_d))
    u1 = v_d * np.cos(theta_e) + kx * x_e
    u2 = omega_d + v_d * (ky * y_e + kth * np.sin(theta_e))
    return _same_shape(u1, u2)


def jiang_nijmeijer(x_e, y_e, theta_e, v_d, omega_d, c1=1.0, gamma=2.0, c2=2.0):
    """Jiang & Nijmeijer (1997) / Samson tracking law.

    Parameters
    ----------
    x_e, y_e, theta_e : array_like
        Vehicle-frame tracking errors.
    v_d, omega_d : array_like
        Reference speed and turn rate.
    c1, gamma, c2 : float
        Positive gains.

    Returns
    -------
    u1, u2 : numpy.ndarray
        ``u1 = v_d cos(theta_e) + c1 x_e``,
        ``u2 = omega_d + gamma v_d y_e sinc(theta_e) + c2 theta_e`` with
        ``sinc(x) = sin(x)/x``, ``sinc(0) = 1``.
    """
    x_e, y_e, theta_e, v_d = (np.asarray(a, dtype=float) for a in (x_e, y_e, theta_e, v_d))
    u1 = v_d * np.cos(theta_e) + c1 * x_e
    u2 = omega_d + gamma * v_d * y_e * _sinc(theta_e) + c2 * theta_e
    return _same_shape(u1, u2)


# ---------------------------------------------------------------------------
# Lyapunov functions


def lyapunov_paper(x_e, y_e, theta_e, v_d, omega_d, k1=0.8, k2=0.5, eps=0.05):
    """``V0 + V2`` of the paper: ``theta_e^2/2 + y_e^2/2 + chi^2/2``.

    Parameters
    ----------
    x_e, y_e, theta_e, v_d, omega_d : array_like
        As for :func:`paper`.
    k1, k2, eps : float
        Gains of :func:`paper`; ``k2`` does not enter ``V``.

    Returns
    -------
    numpy.ndarray
        ``V``, with ``chi = x_e - psi`` as in :func:`paper`.

    Notes
    -----
    Because of the eq. (12)/(13) errata only ``V0 = theta_e^2/2`` is
    guaranteed to be non-increasing; ``V2`` may grow while ``theta_e != 0``.
    """
    x_e, y_e, theta_e, v_d = (np.asarray(a, dtype=float) for a in (x_e, y_e, theta_e, v_d))
    _, chi = _paper_terms(x_e, y_e, theta_e, v_d, omega_d, k1, eps)
    return 0.5 * (theta_e**2 + y_e**2 + chi**2)


def lyapunov_kanayama(x_e, y_e, theta_e, v_d, omega_d, kx=1.0, ky=2.0, kth=2.0):
    """Kanayama's Lyapunov function ``(x_e^2 + y_e^2)/2 + (1 - cos(theta_e))/ky``.

    Along eq. (4) under :func:`kanayama`,
    ``V' = -kx x_e^2 - v_d (kth/ky) sin^2(theta_e) <= 0`` for ``v_d >= 0``.

    Parameters
    ----------
    x_e, y_e, theta_e, v_d, omega_d : array_like
        As for :func:`kanayama`.
    kx, ky, kth : float
        Gains of :func:`kanayama`; only ``ky`` enters ``V``.

    Returns
    -------
    numpy.ndarray
        ``V``.
    """
    x_e, y_e, theta_e = (np.asarray(a, dtype=float) for a in (x_e, y_e, theta_e))
    return 0.5 * (x_e**2 + y_e**2) + (1.0 - np.cos(theta_e)) / ky


def lyapunov_jiang_nijmeijer(x_e, y_e, theta_e, v_d, omega_d, c1=1.0, gamma=2.0, c2=2.0):
    """Jiang-Nijmeijer Lyapunov function ``(x_e^2 + y_e^2)/2 + theta_e^2/(2 gamma)``.

    Along eq. (4) under :func:`jiang_nijmeijer`,
    ``V' = -c1 x_e^2 - (c2/gamma) theta_e^2 <= 0``.

    Parameters
    ----------
    x_e, y_e, theta_e, v_d, omega_d : array_like
        As for :func:`jiang_nijmeijer`.
    c1, gamma, c2 : float
        Gains of :func:`jiang_nijmeijer`; only ``gamma`` enters ``V``.

    Returns
    -------
    numpy.ndarray
        ``V``.
    """
    x_e, y_e, theta_e = (np.asarray(a, dtype=float) for a in (x_e, y_e, theta_e))
    return 0.5 * (x_e**2 + y_e**2) + theta_e**2 / (2.0 * gamma)


# ---------------------------------------------------------------------------
# registry


@dataclass(frozen=True)
class Controller:
    """A tracking law with its Lyapunov function.

    Attributes
    ----------
    law : callable
        ``law(x_e, y_e, theta_e, v_d, omega_d, **gains) -> (u1, u2)``.
    lyapunov : callable
        ``lyapunov(x_e, y_e, theta_e, v_d, omega_d, **gains) -> V``.
    gains : tuple of str
        Names of the gain keywords accepted by ``law`` and ``lyapunov``.
    """

    law: Callable
    lyapunov: Callable
    gains: tuple

    def default_gains(self):
        """Return the law's default gains as a ``{name: value}`` dict."""
        params = inspect.signature(self.law).parameters
        return {name: params[name].default for name in self.gains}


CONTROLLERS = {
    "paper": Controller(paper, lyapunov_paper, ("k1", "k2", "eps")),
    "kanayama": Controller(kanayama, lyapunov_kanayama, ("kx", "ky", "kth")),
    "jiang-nijmeijer": Controller(
        jiang_nijmeijer, lyapunov_jiang_nijmeijer, ("c1", "gamma", "c2")
    ),
}
