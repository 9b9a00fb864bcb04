"""The paper's single-UAV tracking case (paper section V, Fig. 2; MODEL.md section 3).

One unicycle tracks a reference that starts at pose ``(0, 0, 0)`` and moves
with constant ``(v_d, omega_d)``: a circle of radius ``v_d/omega_d``
(radius 1 for the paper's ``v_d = omega_d = 0.5``). The vehicle starts where
the vehicle-frame error equals ``e0 = (x_e, y_e, theta_e)`` (the paper's
``[1.0, 0.8, 1.0]``). Every step the errors are measured from the actual
poses, the selected law gives ``(u1, u2)``, the inputs are saturated and held
over the step while the vehicle moves on the exact arc (or by RK4).

Pure computation; plotting lives in :mod:`baitball.viz.tracking_figures`.
"""

from __future__ import annotations

import numpy as np

from .parameters import Controller as ControllerConfig
from .models.control import CONTROLLERS, tracking_error
from .models.dynamics import METHODS, integrate, saturate
from .models.planar import wrap

__all__ = ["simulate_tracking", "lyapunov", "reference_circle", "KEYS"]

#: Keys of the dict returned by :func:`simulate_tracking`.
KEYS = ("t", "x_e", "y_e", "theta_e", "u1", "u2", "x", "y", "theta", "x_r", "y_r", "theta_r")


def _controller(kind):
    try:
        return CONTROLLERS[kind]
    except KeyError:
        raise ValueError(
            f"unknown controller {kind!r}; expected one of {sorted(CONTROLLERS)}"
        ) from None


def _gains(kind, gains):
    ctrl = _controller(kind)
    merged = ControllerConfig().gains(kind)
    if gains:
        unknown = set(gains) - set(ctrl.gains)
        if unknown:
            raise ValueError(f"unknown gains {sorted(unknown)} for controller {kind!r}")
        merged.update(gains)
    return ctrl, merged


def reference_circle(t, v_d, omega_d):
    """Closed-form pose of the reference unicycle started at ``(0, 0, 0)``.

    Parameters
    ----------
    t : array_like
        Times (s).
    v_d, omega_d : float
        Reference speed and turn rate.

    Returns
    -------
    x_r, y_r, theta_r : numpy.ndarray
        ``x_r = (v_d/omega_d) sin(omega_d t)``,
        ``y_r = (v_d/omega_d) (1 - cos(omega_d t))``, ``theta_r = wrap(omega_d t)``;
        written as a chord ``v_d t sinc(omega_d t/2)`` at angle ``omega_d t/2``
        so that ``omega_d = 0`` is the straight line.
    """
    t = np.asarray(t, dtype=float)
    half = 0.5 * omega_d * t
    chord = v_d * t * np.sinc(half / np.pi)
    return chord * np.cos(half), chord * np.sin(half), np.array([wrap(a) for a in omega_d * t])


def simulate_tracking(
    kind="paper",
    gains=None,
    v_d=0.5,
    omega_d=0.5,
    e0=(1.0, 0.8, 1.0),
    t_end=30.0,
    dt=0.01,
    u1_max=2.0,
    omega_max=3.0,
    method="arc",
):
    """Simulate one unicycle tracking the circular reference of paper Fig. 2.

    Parameters
    ----------
    kind : {"paper", "kanayama", "jiang-nijmeijer"}
        Tracking law (see :data:`baitball.models.control.CONTROLLERS`).
    gains : dict, optional
        Gain overrides, e.g. ``{"k1": 0.8, "k2": 0.5}``; missing gains take
        the law's defaults.
    v_d, omega_d : float
        Reference speed and turn rate (paper: 0.5 and 0.5).
    e0 : tuple of float
        Initial error ``(x_e(0), y_e(0), theta_e(0))`` (paper: ``(1.0, 0.8, 1.0)``).
    t_end : float
        Duration (s).
    dt : float
        Control step (s); inputs are held over each step.
    u1_max, omega_max : float
        Input limits, see :func:`baitball.models.dynamics.saturate`.
    method : {"arc", "rk4"}
        Vehicle integration, see :func:`baitball.models.dynamics.integrate`.

    Returns
    -------
    dict of str to numpy.ndarray
        1-D arrays keyed by :data:`KEYS`, one row per time ``t = 0, dt, ...``.
        ``u1``, ``u2`` are the saturated inputs applied from that time on;
        the last row holds the inputs computed at the final state.
        ``theta`` and ``theta_r`` are wrapped to ``[-pi, pi)``.
    """
    ctrl, g = _gains(kind, gains)
    n = int(round(t_end / dt))
    t = dt * np.arange(n + 1)
    x_r, y_r, theta_r = reference_circle(t, v_d, omega_d)

    # Initial vehicle pose from e0: theta = theta_r - theta_e and
    # pos_r - pos = R(theta) [x_e, y_e], inverting tracking_error.
    xe0, ye0, the0 = (float(e) for e in e0)
    if method not in METHODS:
        raise ValueError(f"unknown method {method!r}; expected one of {METHODS}")
    how = METHODS.index(method)
    theta = float(wrap(theta_r[0] - the0))
    c, s = np.cos(theta), np.sin(theta)
    x, y = x_r[0] - (c * xe0 - s * ye0), y_r[0] - (s * xe0 + c * ye0)
    gains = tuple(g[k] for k in ctrl.gains)

    out = {k: np.empty(n + 1) for k in KEYS}
    out["t"], out["x_r"], out["y_r"], out["theta_r"] = t, x_r, y_r, theta_r
    for i in range(n + 1):
        x_e, y_e, theta_e = tracking_error(x, y, theta, x_r[i], y_r[i], theta_r[i])
        u1, u2 = ctrl.law(x_e, y_e, theta_e, v_d, omega_d, *gains)
        u1, u2 = saturate(u1, u2, u1_max, omega_max)
        out["x_e"][i], out["y_e"][i], out["theta_e"][i] = x_e, y_e, theta_e
        out["u1"][i], out["u2"][i] = u1, u2
        out["x"][i], out["y"][i], out["theta"][i] = x, y, theta
        if i < n:
            x, y, theta = integrate(how, x, y, theta, u1, u2, dt)
    return out


def lyapunov(kind, data, gains=None, *, v_d=0.5, omega_d=0.5):
    """Lyapunov function of the law along a run of :func:`simulate_tracking`.

    Parameters
    ----------
    kind : {"paper", "kanayama", "jiang-nijmeijer"}
        Tracking law the run used.
    data : dict
        Output of :func:`simulate_tracking`.
    gains : dict, optional
        The gains the run used (defaults as in :func:`simulate_tracking`).
    v_d, omega_d : float, keyword-only
        The reference of the run; ``V`` of the paper's law depends on them
        through ``chi``, and they are not stored in ``data``.

    Returns
    -------
    numpy.ndarray
        ``V`` at every row of ``data``. For ``"paper"`` this is
        ``V0 + V2 = theta_e^2/2 + y_e^2/2 + chi^2/2``.
    """
    ctrl, g = _gains(kind, gains)
    gains = tuple(g[k] for k in ctrl.gains)
    return np.array([ctrl.lyapunov(a, b, c, v_d, omega_d, *gains)
                     for a, b, c in zip(data["x_e"], data["y_e"], data["theta_e"])])
