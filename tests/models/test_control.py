"""Tracking errors, reference generation and the three tracking laws.

Closed-loop properties are checked on the error dynamics of paper eq. (4)
integrated by scipy, independently of the vehicle simulation.
"""

import inspect
import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from baitball.models.control import (
    CONTROLLERS,
    jiang_nijmeijer,
    kanayama,
    paper,
    reference_from_velocity,
    reference_pose,
    tracking_error,
)

V_D = OMEGA_D = 0.5  # paper section V
E0 = (1.0, 0.8, 1.0)


def error_ode(law, gains, e0, t_end, v_d=V_D, omega_d=OMEGA_D, n=3001):
    """Paper eq. (4) closed with ``law``, unsaturated; ``n=None``: solver steps."""

    def rhs(t, e):
        x_e, y_e, th_e = e
        u1, u2 = law(x_e, y_e, th_e, v_d, omega_d, **gains)
        return [
            v_d * np.cos(th_e) + u2 * y_e - u1,
            v_d * np.sin(th_e) - u2 * x_e,
            omega_d - u2,
        ]

    t = None if n is None else np.linspace(0.0, t_end, n)
    return solve_ivp(rhs, (0.0, t_end), e0, t_eval=t, rtol=1e-9, atol=1e-12)


# ------------------------------------------------------------ tracking_error


def test_tracking_error_hand_cases():
    # vehicle at the origin facing +x: errors are the world offsets
    x_e, y_e, th_e = tracking_error([0.0, 0.0], 0.0, [1.0, 2.0], 0.3)
    assert (x_e, y_e, th_e) == pytest.approx((1.0, 2.0, 0.3))
    # facing +y: the reference is 2 ahead and 1 to the right (negative y_e)
    x_e, y_e, _ = tracking_error([0.0, 0.0], np.pi / 2, [1.0, 2.0], 0.0)
    assert (x_e, y_e) == pytest.approx((2.0, -1.0))
    # facing -x from (1, 1), reference at (0, 1): 1 ahead
    x_e, y_e, th_e = tracking_error([1.0, 1.0], np.pi, [0.0, 1.0], np.pi)
    assert (x_e, y_e, th_e) == pytest.approx((1.0, 0.0, 0.0), abs=1e-15)


def test_tracking_error_theta_wrapped():
    _, _, th_e = tracking_error([0.0, 0.0], -3.0, [0.0, 0.0], 3.0)
    assert th_e == pytest.approx(6.0 - 2 * np.pi)
    _, _, th_e = tracking_error(np.zeros((50, 2)), np.linspace(-9, 9, 50), np.zeros((50, 2)), 4.0)
    assert np.all(th_e >= -np.pi) and np.all(th_e < np.pi)


def test_tracking_error_invariant_under_rigid_motion():
    rng = np.random.default_rng(3)
    pos, pos_r = rng.normal(size=(2, 10, 2))
    th, th_r = rng.uniform(-np.pi, np.pi, (2, 10))
    e = tracking_error(pos, th, pos_r, th_r)
    phi, shift = 1.1, np.array([3.0, -7.0])
    rot = np.array([[np.cos(phi), -np.sin(phi)], [np.sin(phi), np.cos(phi)]])
    e2 = tracking_error(pos @ rot.T + shift, th + phi, pos_r @ rot.T + shift, th_r + phi)
    for a, b in zip(e, e2):
        np.testing.assert_allclose(np.cos(a), np.cos(b), atol=1e-12)
        np.testing.assert_allclose(np.sin(a), np.sin(b), atol=1e-12)
    # the distance is preserved by the change of frame
    np.testing.assert_allclose(np.hypot(e[0], e[1]), np.linalg.norm(pos_r - pos, axis=-1))


# ------------------------------------------------------------------ reference


def test_reference_from_velocity_heading_and_hold():
    v = np.array([[1.0, 1.0], [0.0, 0.0], [1e-9, -1e-9], [0.0, -2.0]])
    prev = np.array([0.5, 0.5, -1.0, 0.0])
    v_d, th_d, om = reference_from_velocity(v, prev, 0.1, 1e-6)
    np.testing.assert_allclose(v_d, [np.sqrt(2), 0.0, np.sqrt(2) * 1e-9, 2.0])
    np.testing.assert_allclose(th_d, [np.pi / 4, 0.5, -1.0, -np.pi / 2])
    np.testing.assert_allclose(om, [(np.pi / 4 - 0.5) / 0.1, 0.0, 0.0, -np.pi / 2 / 0.1])


def test_reference_omega_wraps_across_pi():
    dt = 0.1
    prev = np.pi - 0.1
    v = [np.cos(-np.pi + 0.1), np.sin(-np.pi + 0.1)]  # 0.2 rad further ccw
    _, th_d, om = reference_from_velocity(v, prev, dt, 1e-6)
    assert th_d == pytest.approx(-np.pi + 0.1)
    assert om == pytest.approx(0.2 / dt)
    _, _, om = reference_from_velocity([np.cos(prev), np.sin(prev)], -np.pi + 0.1, dt, 1e-6)
    assert om == pytest.approx(-0.2 / dt)


def test_reference_pose_at_zero_and_straight():
    pos0, th_d = np.array([1.0, -2.0]), 0.6
    p, t = reference_pose(pos0, th_d, 0.8, 1.3, 0.0)
    np.testing.assert_allclose(p, pos0)
    assert t == pytest.approx(th_d)
    p, t = reference_pose(pos0, th_d, 0.8, 0.0, 2.5)
    np.testing.assert_allclose(p, pos0 + 0.8 * 2.5 * np.array([np.cos(th_d), np.sin(th_d)]))
    assert t == pytest.approx(th_d)


def test_reference_pose_on_circle():
    pos0, th_d, v_d, om, s = np.array([0.0, 0.0]), 0.0, 0.5, 0.5, 2.0
    p, t = reference_pose(pos0, th_d, v_d, om, s)
    r = v_d / om
    np.testing.assert_allclose(p, [r * np.sin(om * s), r * (1 - np.cos(om * s))], atol=1e-14)
    assert t == pytest.approx(om * s)


# ------------------------------------------------------------- law formulas

POINT = dict(x_e=0.3, y_e=-0.7, theta_e=0.4, v_d=0.9, omega_d=-0.2)


def test_paper_law_formula():
    x, y, th, v, w = POINT.values()
    k1, k2 = 0.8, 0.5
    u2 = k1 * th + w
    psi = v * math.sin(th) / u2 + u2 * y
    chi = x - psi
    u1 = v * math.cos(th) - v * u2 * math.sin(th) + u2**2 * x + k2 * chi
    assert paper(**POINT, eps=0.0) == pytest.approx((u1, u2), rel=1e-14)
    # the regularisation replaces 1/u2 by u2/(u2^2 + eps^2)
    eps = 0.05
    psi = v * math.sin(th) * u2 / (u2**2 + eps**2) + u2 * y
    u1 = v * math.cos(th) - v * u2 * math.sin(th) + u2**2 * x + k2 * (x - psi)
    assert paper(**POINT) == pytest.approx((u1, u2), rel=1e-14)


def test_paper_paper_case_initial_input():
    # paper section V at t = 0: u2 = 1.3, psi = 0.5 sin(1)/1.3 + 1.04
    u2 = 1.3
    psi = 0.5 * math.sin(1.0) / u2 + u2 * 0.8
    u1 = 0.5 * math.cos(1.0) - 0.5 * u2 * math.sin(1.0) + u2**2 * 1.0 + 0.5 * (1.0 - psi)
    assert paper(1.0, 0.8, 1.0, 0.5, 0.5, eps=0.0) == pytest.approx((u1, u2))


def test_paper_exact_law_at_zero_turn_rate_is_finite():
    # u2 = k1 theta_e + omega_d = 0 exactly
    u1, u2 = paper(0.2, 0.1, -0.625, 0.5, 0.5, eps=0.0)
    assert u2 == 0.0 and np.isfinite(u1)
    # regularised: |u2/(u2^2 + eps^2)| <= 1/(2 eps)
    th = np.linspace(-1.0, 1.0, 2001)
    u1, _ = paper(0.0, 0.0, th, 0.5, 0.5)
    assert np.all(np.isfinite(u1)) and np.max(np.abs(u1)) < 10.0


def test_kanayama_formula():
    x, y, th, v, w = POINT.values()
    u1 = v * math.cos(th) + 1.0 * x
    u2 = w + v * (2.0 * y + 2.0 * math.sin(th))
    assert kanayama(**POINT) == pytest.approx((u1, u2), rel=1e-14)


def test_jiang_nijmeijer_formula():
    x, y, th, v, w = POINT.values()
    u1 = v * math.cos(th) + 1.0 * x
    u2 = w + 2.0 * v * y * math.sin(th) / th + 2.0 * th
    assert jiang_nijmeijer(**POINT) == pytest.approx((u1, u2), rel=1e-14)
    # sinc(0) = 1
    _, u2 = jiang_nijmeijer(0.0, 0.5, 0.0, 1.0, 0.0)
    assert u2 == pytest.approx(2.0 * 1.0 * 0.5)


def test_laws_broadcast():
    shape = (4, 6)
    z = np.zeros(shape)
    for ctrl in CONTROLLERS.values():
        u1, u2 = ctrl.law(z, z, z, 0.5, 0.3)
        assert u1.shape == shape and u2.shape == shape
        np.testing.assert_allclose(u1, 0.5)
        np.testing.assert_allclose(u2, 0.3)
        assert ctrl.lyapunov(z, z, z, 0.5, 0.3).shape == shape


def test_registry_gain_names_match_signatures():
    assert set(CONTROLLERS) == {"paper", "kanayama", "jiang-nijmeijer"}
    for ctrl in CONTROLLERS.values():
        for fn in (ctrl.law, ctrl.lyapunov):
            params = inspect.signature(fn).parameters
            assert list(params)[:5] == ["x_e", "y_e", "theta_e", "v_d", "omega_d"]
            assert tuple(list(params)[5:]) == ctrl.gains
        assert set(ctrl.default_gains()) == set(ctrl.gains)
    assert CONTROLLERS["paper"].default_gains() == {"k1": 0.8, "k2": 0.5, "eps": 0.05}


def test_lyapunov_zero_at_origin_positive_elsewhere():
    for ctrl in CONTROLLERS.values():
        assert ctrl.lyapunov(0.0, 0.0, 0.0, V_D, OMEGA_D) == pytest.approx(0.0)
        assert ctrl.lyapunov(*E0, V_D, OMEGA_D) > 0.0


# --------------------------------------------------------- closed-loop (eq. 4)


@pytest.mark.parametrize("kind", sorted(CONTROLLERS))
def test_error_dynamics_converge(kind):
    ctrl = CONTROLLERS[kind]
    sol = error_ode(ctrl.law, ctrl.default_gains(), E0, 40.0)
    assert sol.success
    assert np.max(np.abs(sol.y[:, -1])) < 1e-4


@pytest.mark.parametrize("kind", ["kanayama", "jiang-nijmeijer"])
def test_lyapunov_non_increasing_along_error_dynamics(kind):
    ctrl = CONTROLLERS[kind]
    g = ctrl.default_gains()
    for e0 in (E0, (-1.0, 0.5, -2.0), (0.5, -1.5, 2.5)):
        sol = error_ode(ctrl.law, g, e0, 30.0, n=6001)
        assert sol.success
        V = ctrl.lyapunov(*sol.y, V_D, OMEGA_D, **g)
        assert np.max(np.diff(V)) <= 1e-9
        assert V[-1] < 1e-3 * V[0]


def test_paper_heading_lyapunov_non_increasing():
    # Only V0 = theta_e^2/2 is guaranteed (eqs. 12-13 errata); V2 is not.
    for e0 in (E0, (-0.5, 1.0, 0.7), (1.0, 0.8, -0.3)):
        sol = error_ode(paper, {}, e0, 30.0, n=6001)
        assert sol.success
        V0 = 0.5 * sol.y[2] ** 2
        assert np.max(np.diff(V0)) <= 1e-9
        # theta_e' = -k1 theta_e exactly
        np.testing.assert_allclose(sol.y[2], e0[2] * np.exp(-0.8 * sol.t), atol=1e-8)


def test_paper_regularised_matches_exact_on_paper_case():
    reg = error_ode(paper, {"eps": 0.05}, E0, 30.0)
    exact = error_ode(paper, {"eps": 0.0}, E0, 30.0)
    assert reg.success and exact.success
    assert np.max(np.abs(reg.y - exact.y)) < 1e-3


def test_paper_exact_law_singular_from_negative_heading_error():
    """Documents the 1/u2 defect: u2 = 0.5 - 0.8 exp(-0.8 t) crosses zero."""
    e0 = (1.0, 0.8, -1.0)

    def u1_along(eps):
        # at the solver's own steps, which crowd towards the singularity
        sol = error_ode(paper, {"eps": eps}, e0, 30.0, n=None)
        u1, _ = paper(*sol.y, V_D, OMEGA_D, eps=eps)
        return sol, u1

    exact, u1_exact = u1_along(0.0)
    reg, u1_reg = u1_along(0.05)
    assert np.all(np.isfinite(u1_exact))
    assert np.max(np.abs(u1_exact)) > 100.0
    # the exact ODE cannot be continued past the crossing time ln(1.6)/0.8
    assert exact.t[-1] < math.log(1.6) / 0.8 + 1e-3
    assert reg.success and np.max(np.abs(u1_reg)) < 5.0
    assert np.max(np.abs(reg.y[:, -1])) < 1e-4

