"""Tracking errors, the reference heading and the three tracking laws (MODEL.md §2-3).

Closed-loop properties are checked on the error dynamics of paper eq. (4) integrated by
scipy, independently of the vehicle simulation; one test flies the paper's single-UAV
case with the vehicle kinematics and compares it with that solution.
"""

import math
from typing import get_args

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from baitball.config import Config, ControllerKind
from baitball.engine.params import option
from baitball.models import control, dynamics

PI = math.pi
V_D = OMEGA_D = 0.5          # paper section V
E0 = (1.0, 0.8, 1.0)
CTRL = Config().controller
KINDS = ("paper", "kanayama", "jiang-nijmeijer")


def gains(kind, **over):
    """The schema's default gains of ``kind``, in the schema's order."""
    g = CTRL.gains(kind)
    g.update(over)
    return tuple(g.values())


def error_ode(law, g, e0, t_end, v_d=V_D, omega_d=OMEGA_D, n=3001):
    """Paper eq. (4) closed with ``law``, unsaturated; ``n=None``: the solver's steps."""

    def rhs(t, e):
        x_e, y_e, th_e = e
        u1, u2 = law(x_e, y_e, th_e, v_d, omega_d, *g)
        return [v_d * math.cos(th_e) + u2 * y_e - u1,
                v_d * math.sin(th_e) - u2 * x_e,
                omega_d - u2]

    t = None if n is None else np.linspace(0.0, t_end, n)
    return solve_ivp(rhs, (0.0, t_end), e0, t_eval=t, rtol=1e-9, atol=1e-12)


def eq4(law, g, e, v_d, omega_d):
    x_e, y_e, th_e = e
    u1, u2 = law(x_e, y_e, th_e, v_d, omega_d, *g)
    return np.array([v_d * math.cos(th_e) + u2 * y_e - u1,
                     v_d * math.sin(th_e) - u2 * x_e,
                     omega_d - u2])


# ------------------------------------------------------------------ schema codes


def test_law_codes_follow_the_schema():
    assert option("controller.kind", "paper") == control.PAPER
    assert option("controller.kind", "kanayama") == control.KANAYAMA
    assert option("controller.kind", "jiang-nijmeijer") == control.JIANG_NIJMEIJER
    assert get_args(ControllerKind) == KINDS
    assert option("controller.kind_predators", "kanayama") == control.KANAYAMA


def test_registry_gain_names_in_the_schemas_order():
    assert set(control.CONTROLLERS) == set(KINDS)
    for kind in KINDS:
        assert control.CONTROLLERS[kind].gains == tuple(CTRL.gains(kind))
    assert control.CONTROLLERS["paper"].law is control.paper
    assert control.CONTROLLERS["kanayama"].lyapunov is control.lyapunov_kanayama
    assert control.CONTROLLERS["jiang-nijmeijer"].law is control.jiang_nijmeijer


@pytest.mark.parametrize("kind", KINDS)
def test_law_dispatches_with_gains_in_order(kind):
    code = option("controller.kind", kind)
    fn = control.CONTROLLERS[kind].law
    g = (0.7, 1.9, 0.3)
    e = (0.3, -0.7, 0.4, 0.9, -0.2)
    assert control.law(code, *g, *e) == fn(*e, *g)


# ---------------------------------------------------------------- tracking_error


def test_tracking_error_hand_cases():
    # facing +x from the origin: the errors are the world offsets
    assert control.tracking_error(0.0, 0.0, 0.0, 1.0, 2.0, 0.3) == pytest.approx((1.0, 2.0, 0.3))
    # facing +y: the reference is 2 ahead and 1 to the right (negative y_e)
    x_e, y_e, _ = control.tracking_error(0.0, 0.0, PI / 2, 1.0, 2.0, 0.0)
    assert (x_e, y_e) == pytest.approx((2.0, -1.0))
    # facing -x from (1, 1), reference at (0, 1): 1 ahead
    e = control.tracking_error(1.0, 1.0, PI, 0.0, 1.0, PI)
    assert e == pytest.approx((1.0, 0.0, 0.0), abs=1e-15)


def test_tracking_error_heading_wrapped():
    _, _, th_e = control.tracking_error(0.0, 0.0, -3.0, 0.0, 0.0, 3.0)
    assert th_e == pytest.approx(6.0 - 2 * PI)
    for th in np.linspace(-9, 9, 50):
        _, _, th_e = control.tracking_error(0.0, 0.0, th, 0.0, 0.0, 4.0)
        assert -PI <= th_e < PI


def test_tracking_error_invariant_under_rigid_motion():
    rng = np.random.default_rng(3)
    phi, sx, sy = 1.1, 3.0, -7.0
    c, s = math.cos(phi), math.sin(phi)
    for _ in range(20):
        (x, y), (xr, yr) = rng.normal(size=(2, 2))
        th, thr = rng.uniform(-PI, PI, 2)
        e = control.tracking_error(x, y, th, xr, yr, thr)
        e2 = control.tracking_error(c * x - s * y + sx, s * x + c * y + sy, th + phi,
                                    c * xr - s * yr + sx, s * xr + c * yr + sy, thr + phi)
        assert e2[:2] == pytest.approx(e[:2], abs=1e-12)
        assert math.cos(e2[2]) == pytest.approx(math.cos(e[2]), abs=1e-12)
        assert math.sin(e2[2]) == pytest.approx(math.sin(e[2]), abs=1e-12)
        # a change of frame keeps the distance
        assert math.hypot(e[0], e[1]) == pytest.approx(math.hypot(xr - x, yr - y))


# ---------------------------------------------- the reference: heading, rate, leash


def test_command_heading_follows_the_velocity():
    assert control.command_heading(math.sqrt(2), PI / 4, 0.5, 1e-6) == PI / 4
    assert control.command_heading(2.0, -PI / 2, 0.0, 1e-6) == -PI / 2
    # a heading given out of range is wrapped
    assert control.command_heading(1.0, PI + 0.1, 0.0, 1e-6) == pytest.approx(-PI + 0.1)


def test_command_heading_held_below_v_eps():
    assert control.command_heading(0.0, 0.0, 0.5, 1e-6) == 0.5
    assert control.command_heading(1e-9 * math.sqrt(2), -PI / 4, -1.0, 1e-6) == -1.0
    assert control.command_heading(1e-6, 2.0, -1.0, 1e-6) == 2.0  # at v_eps it turns


def test_command_rate_is_a_first_order_filter_of_the_heading_change():
    dt, tau = 0.1, 0.2
    a = 1 - math.exp(-dt / tau)
    # a = 1 - exp(-dt / tau) of the way from the old rate to the step's quotient
    om = control.command_rate(0.3, 0.5, 0.4, dt, tau)
    assert om == pytest.approx(0.3 + a * ((0.5 - 0.4) / dt - 0.3), rel=1e-12)
    # the short way across pi, both ways round
    assert control.command_rate(0.0, -PI + 0.1, PI - 0.1, dt, tau) == pytest.approx(a * 2.0)
    assert control.command_rate(0.0, PI - 0.1, -PI + 0.1, dt, tau) == pytest.approx(-a * 2.0)


@pytest.mark.parametrize("dt", [0.2, 0.1, 0.05, 0.025, 0.01])
def test_a_turn_of_the_command_is_fed_forward_whole_at_any_dt(dt):
    # the command turns by 1 rad once; omega_d integrates to that turn (closed form: the
    # discrete filter's impulse response sums to 1), spread over tau whatever dt
    tau, turn = 0.2, 1.0
    om, total, th = 0.0, 0.0, 0.0
    for i in range(int(round(5.0 / dt))):
        new = turn if i >= 1 else 0.0
        om = control.command_rate(om, new, th, dt, tau)
        th = new
        total += om * dt
    assert total == pytest.approx(turn, rel=1e-6)
    # and the rate decays with the time constant tau: after 1 s, exp(-1 / tau) of its peak
    om, th, peak = 0.0, 0.0, None
    for i in range(int(round(1.0 / dt)) + 1):
        new = turn if i >= 1 else 0.0
        om = control.command_rate(om, new, th, dt, tau)
        th = new
        peak = om if peak is None or i == 1 else peak
    assert om / peak == pytest.approx(math.exp(-(1.0 - dt) / tau), rel=1e-9)


def test_leash_holds_the_reference_within_lead_max():
    # within reach: unchanged
    assert control.leash(1.0, 2.0, 1.3, 2.4, 0.5) == (1.0, 2.0)
    # beyond: on the circle of radius lead_max, on the line to the vehicle
    xr, yr = control.leash(4.0, 6.0, 1.0, 2.0, 0.5)
    assert math.hypot(xr - 1.0, yr - 2.0) == pytest.approx(0.5)
    assert (xr - 1.0, yr - 2.0) == pytest.approx((0.3, 0.4))


# ------------------------------------------------------------------ law formulas

POINT = (0.3, -0.7, 0.4, 0.9, -0.2)   # x_e, y_e, theta_e, v_d, omega_d


def test_paper_law_formula():
    x, y, th, v, w = POINT
    k1, k2 = 0.8, 0.5
    u2 = k1 * th + w
    psi = v * math.sin(th) / u2 + u2 * y
    u1 = v * math.cos(th) - v * u2 * math.sin(th) + u2 ** 2 * x + k2 * (x - psi)
    assert control.paper(*POINT, k1, k2, 0.0) == pytest.approx((u1, u2), rel=1e-14)
    # the regularisation replaces 1/u2 by u2/(u2^2 + eps^2)
    eps = 0.05
    psi = v * math.sin(th) * u2 / (u2 ** 2 + eps ** 2) + u2 * y
    u1 = v * math.cos(th) - v * u2 * math.sin(th) + u2 ** 2 * x + k2 * (x - psi)
    assert control.paper(*POINT, k1, k2, eps) == pytest.approx((u1, u2), rel=1e-14)


def test_paper_paper_case_initial_input():
    # paper section V at t = 0: u2 = 1.3, psi = 0.5 sin(1)/1.3 + 1.04
    u2 = 1.3
    psi = 0.5 * math.sin(1.0) / u2 + u2 * 0.8
    u1 = 0.5 * math.cos(1.0) - 0.5 * u2 * math.sin(1.0) + u2 ** 2 * 1.0 + 0.5 * (1.0 - psi)
    assert control.paper(1.0, 0.8, 1.0, 0.5, 0.5, 0.8, 0.5, 0.0) == pytest.approx((u1, u2))


def test_paper_exact_law_at_zero_turn_rate_is_finite():
    # u2 = k1 theta_e + omega_d = 0 exactly: the exact law returns psi = u2 y_e = 0
    u1, u2 = control.paper(0.2, 0.1, -0.625, 0.5, 0.5, 0.8, 0.5, 0.0)
    assert u2 == 0.0
    assert u1 == pytest.approx(0.5 * math.cos(-0.625) + 0.5 * 0.2)
    # regularised: |u2/(u2^2 + eps^2)| <= 1/(2 eps), u1 stays bounded through u2 = 0
    u1s = [control.paper(0.0, 0.0, th, 0.5, 0.5, 0.8, 0.5, 0.05)[0]
           for th in np.linspace(-1.0, 1.0, 2001)]
    assert np.all(np.isfinite(u1s)) and np.max(np.abs(u1s)) < 10.0


def test_kanayama_formula():
    x, y, th, v, w = POINT
    u1 = v * math.cos(th) + 1.0 * x
    u2 = w + v * (2.0 * y + 3.0 * math.sin(th))
    assert control.kanayama(*POINT, 1.0, 2.0, 3.0) == pytest.approx((u1, u2), rel=1e-14)


def test_jiang_nijmeijer_formula():
    x, y, th, v, w = POINT
    u1 = v * math.cos(th) + 1.5 * x
    u2 = w + 2.0 * v * y * math.sin(th) / th + 3.0 * th
    assert control.jiang_nijmeijer(*POINT, 1.5, 2.0, 3.0) == pytest.approx((u1, u2), rel=1e-14)
    # sinc(0) = 1
    _, u2 = control.jiang_nijmeijer(0.0, 0.5, 0.0, 1.0, 0.0, 1.0, 2.0, 2.0)
    assert u2 == pytest.approx(2.0 * 1.0 * 0.5)


@pytest.mark.parametrize("kind", KINDS)
def test_laws_at_zero_error_fly_the_reference(kind):
    assert control.CONTROLLERS[kind].law(0.0, 0.0, 0.0, 0.5, 0.3, *gains(kind)) == \
        pytest.approx((0.5, 0.3), abs=1e-15)


# ------------------------------------------------------------- Lyapunov functions


def test_lyapunov_formulas():
    x, y, th, v, w = POINT
    assert control.lyapunov_kanayama(*POINT, 1.0, 2.0, 3.0) == pytest.approx(
        0.5 * (x * x + y * y) + (1 - math.cos(th)) / 2.0, rel=1e-14)
    assert control.lyapunov_jiang_nijmeijer(*POINT, 1.0, 2.0, 3.0) == pytest.approx(
        0.5 * (x * x + y * y) + th * th / 4.0, rel=1e-14)
    k1, eps = 0.8, 0.05
    u2 = k1 * th + w
    chi = x - (v * math.sin(th) * u2 / (u2 ** 2 + eps ** 2) + u2 * y)
    want = 0.5 * (th * th + y * y + chi * chi)
    assert control.lyapunov_paper(*POINT, k1, 0.5, eps) == pytest.approx(want, rel=1e-14)
    assert control.lyapunov_paper(*POINT, k1, 7.0, eps) == pytest.approx(want, rel=1e-14)


@pytest.mark.parametrize("kind", KINDS)
def test_lyapunov_zero_at_origin_positive_elsewhere(kind):
    ctrl = control.CONTROLLERS[kind]
    g = gains(kind)
    assert ctrl.lyapunov(0.0, 0.0, 0.0, V_D, OMEGA_D, *g) == pytest.approx(0.0, abs=1e-15)
    assert ctrl.lyapunov(*E0, V_D, OMEGA_D, *g) > 0.0


@pytest.mark.parametrize("kind", ["kanayama", "jiang-nijmeijer"])
def test_lyapunov_derivative_matches_its_closed_form(kind):
    """``V'`` along eq. (4) by central differences against the docstring's closed form:
    Kanayama ``-K_x x_e^2 - v_d (K_th/K_y) sin^2``, J-N ``-c1 x_e^2 - (c2/gamma) th^2``."""
    ctrl = control.CONTROLLERS[kind]
    g = (1.3, 2.2, 1.7)
    rng = np.random.default_rng(4)
    for _ in range(30):
        e = np.array([rng.uniform(-2, 2), rng.uniform(-2, 2), rng.uniform(-3, 3)])
        v_d, omega_d = rng.uniform(0.1, 1.5), rng.uniform(-1, 1)
        f = eq4(ctrl.law, g, e, v_d, omega_d)
        s = 1e-6
        vp = ctrl.lyapunov(*(e + s * f), v_d, omega_d, *g)
        vm = ctrl.lyapunov(*(e - s * f), v_d, omega_d, *g)
        dv = (vp - vm) / (2 * s)
        x, _, th = e
        if kind == "kanayama":
            want = -g[0] * x * x - v_d * (g[2] / g[1]) * math.sin(th) ** 2
        else:
            want = -g[0] * x * x - (g[2] / g[1]) * th * th
        assert dv == pytest.approx(want, rel=1e-6, abs=1e-8)
        assert dv <= 1e-8


# --------------------------------------------------------- closed loop (eq. 4)


@pytest.mark.parametrize("kind", KINDS)
def test_paper_case_error_dynamics_converge(kind):
    sol = error_ode(control.CONTROLLERS[kind].law, gains(kind), E0, 40.0)
    assert sol.success
    assert np.max(np.abs(sol.y[:, -1])) < 1e-4


@pytest.mark.parametrize("kind", ["kanayama", "jiang-nijmeijer"])
def test_lyapunov_non_increasing_along_error_dynamics(kind):
    ctrl = control.CONTROLLERS[kind]
    g = gains(kind)
    for e0 in (E0, (-1.0, 0.5, -2.0), (0.5, -1.5, 2.5)):
        sol = error_ode(ctrl.law, g, e0, 30.0, n=6001)
        assert sol.success
        V = np.array([ctrl.lyapunov(*e, V_D, OMEGA_D, *g) for e in sol.y.T])
        assert np.max(np.diff(V)) <= 1e-9
        assert V[-1] < 1e-3 * V[0]


def test_paper_heading_lyapunov_non_increasing():
    # only V0 = theta_e^2/2 is guaranteed (eqs. 12-13 errata)
    for e0 in (E0, (-0.5, 1.0, 0.7), (1.0, 0.8, -0.3)):
        sol = error_ode(control.paper, gains("paper"), e0, 30.0, n=6001)
        assert sol.success
        assert np.max(np.diff(0.5 * sol.y[2] ** 2)) <= 1e-9
        # theta_e' = -k1 theta_e exactly
        np.testing.assert_allclose(sol.y[2], e0[2] * np.exp(-0.8 * sol.t), atol=1e-8)


def test_paper_regularised_matches_exact_on_paper_case():
    reg = error_ode(control.paper, gains("paper", eps=0.05), E0, 30.0)
    exact = error_ode(control.paper, gains("paper", eps=0.0), E0, 30.0)
    assert reg.success and exact.success
    assert np.max(np.abs(reg.y - exact.y)) < 1e-3


def test_paper_exact_law_singular_from_negative_heading_error():
    """The 1/u2 defect: u2 = 0.5 - 0.8 exp(-0.8 t) crosses zero at ln(1.6)/0.8."""
    e0 = (1.0, 0.8, -1.0)

    def u1_along(eps):
        sol = error_ode(control.paper, gains("paper", eps=eps), e0, 30.0, n=None)
        g = gains("paper", eps=eps)
        return sol, np.array([control.paper(*e, V_D, OMEGA_D, *g)[0] for e in sol.y.T])

    exact, u1_exact = u1_along(0.0)
    reg, u1_reg = u1_along(0.05)
    assert np.all(np.isfinite(u1_exact))
    assert np.max(np.abs(u1_exact)) > 100.0
    assert exact.t[-1] < math.log(1.6) / 0.8 + 1e-3
    assert reg.success and np.max(np.abs(u1_reg)) < 5.0
    assert np.max(np.abs(reg.y[:, -1])) < 1e-4


@pytest.mark.parametrize("kind, tol", [("paper", 3e-3), ("kanayama", 6e-3),
                                       ("jiang-nijmeijer", 1e-2)])
def test_single_uav_with_zero_order_hold_follows_eq4(kind, tol):
    """The paper's case flown: vehicle and reference integrated by the exact arc, the
    law held over dt = 0.01 (MODEL.md §3: within 2.2e-3, 4.1e-3, ~6e-3 of eq. 4)."""
    law, g, dt, T = control.CONTROLLERS[kind].law, gains(kind), 0.01, 30.0
    n = int(round(T / dt))
    ref = (0.0, 0.0, 0.0)
    xe, ye, te = E0
    th = ref[2] - te
    veh = (ref[0] - (math.cos(th) * xe - math.sin(th) * ye),
           ref[1] - (math.sin(th) * xe + math.cos(th) * ye), th)
    errs = []
    for _ in range(n + 1):
        e = control.tracking_error(*veh, *ref)
        errs.append(e)
        u1, u2 = law(*e, V_D, OMEGA_D, *g)
        veh = dynamics.arc(*veh, u1, u2, dt)
        ref = dynamics.arc(*ref, V_D, OMEGA_D, dt)
    errs = np.array(errs)
    assert errs[0] == pytest.approx(E0, abs=1e-15)
    sol = error_ode(law, g, E0, T, n=n + 1)
    assert np.max(np.abs(errs - sol.y.T)) < tol
    assert np.max(np.abs(errs[int(20 / dt):])) < 1e-3
