"""The paper's single-UAV case (section V, Fig. 2) against the error ODE.

The reference here is paper eq. (4) closed with each law written out again
from its equations and integrated by scipy in continuous time. The
simulation differs from it by design in three ways: it measures the errors
from simulated world poses, it holds the inputs over ``dt = 0.01`` (zero-order
hold), and it saturates them (only Jiang-Nijmeijer's ``u2`` touches
``omega_max`` in its first instants). For the paper's law the reference is
the exact ``1/u2`` law while the simulation uses the default regularisation
``eps = 0.05``; the two differ by < 1e-3 on this case.
"""

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from baitball.tracking_case import KEYS, lyapunov, reference_circle, simulate_tracking

V_D = OMEGA_D = 0.5
E0 = (1.0, 0.8, 1.0)
T_END, DT = 30.0, 0.01


def law_paper(x, y, th, v, w, k1=0.8, k2=0.5):
    u2 = k1 * th + w  # eq. 5
    psi = v * math.sin(th) / u2 + u2 * y  # eq. 10, exact
    return v * math.cos(th) - v * u2 * math.sin(th) + u2 * u2 * x + k2 * (x - psi), u2


def law_kanayama(x, y, th, v, w, kx=1.0, ky=2.0, kth=2.0):
    return v * math.cos(th) + kx * x, w + v * (ky * y + kth * math.sin(th))


def law_jiang_nijmeijer(x, y, th, v, w, c1=1.0, gamma=2.0, c2=2.0):
    sinc = math.sin(th) / th if th != 0.0 else 1.0
    return v * math.cos(th) + c1 * x, w + gamma * v * y * sinc + c2 * th


LAWS = {"paper": law_paper, "kanayama": law_kanayama, "jiang-nijmeijer": law_jiang_nijmeijer}


def track_error_ode(kind, gains, v_d, omega_d, e0, t):
    """Paper eq. (4) under ``kind``'s law, unsaturated, sampled at ``t``."""
    law = LAWS[kind]

    def rhs(_, e):
        x, y, th = e
        u1, u2 = law(x, y, th, v_d, omega_d, **gains)
        return [v_d * math.cos(th) + u2 * y - u1, v_d * math.sin(th) - u2 * x, omega_d - u2]

    sol = solve_ivp(rhs, (t[0], t[-1]), e0, t_eval=t, rtol=1e-9, atol=1e-12)
    assert sol.success
    return sol.y


@pytest.fixture(scope="module")
def runs():
    return {kind: simulate_tracking(kind) for kind in LAWS}


def test_output_layout(runs):
    n = int(round(T_END / DT)) + 1
    for data in runs.values():
        assert tuple(data) == KEYS
        assert all(data[k].shape == (n,) for k in KEYS)
        assert all(np.all(np.isfinite(data[k])) for k in KEYS)
        np.testing.assert_allclose(data["t"], DT * np.arange(n))
        assert np.all((data["u1"] >= 0.0) & (data["u1"] <= 2.0))
        assert np.all(np.abs(data["u2"]) <= 3.0)


def test_initial_error_is_e0(runs):
    for data in runs.values():
        e = [data[k][0] for k in ("x_e", "y_e", "theta_e")]
        assert e == pytest.approx(E0, abs=1e-14)
        # reference starts at (0, 0, 0); the vehicle heading is -theta_e(0)
        assert (data["x_r"][0], data["y_r"][0], data["theta_r"][0]) == (0.0, 0.0, 0.0)
        assert data["theta"][0] == pytest.approx(-E0[2])


def test_reference_is_the_circle(runs):
    data = runs["paper"]
    r = V_D / OMEGA_D
    np.testing.assert_allclose(np.hypot(data["x_r"], data["y_r"] - r), r, atol=1e-12)
    tt = OMEGA_D * data["t"]
    np.testing.assert_allclose(data["x_r"], r * np.sin(tt), atol=1e-12)
    np.testing.assert_allclose(data["y_r"], r * (1 - np.cos(tt)), atol=1e-12)
    np.testing.assert_allclose(np.cos(data["theta_r"]), np.cos(tt), atol=1e-12)
    # straight line when omega_d = 0
    x, y, th = reference_circle([0.0, 2.0], 0.7, 0.0)
    np.testing.assert_allclose([x[1], y[1], th[1]], [1.4, 0.0, 0.0])


def test_recorded_errors_match_recorded_poses(runs):
    data = runs["kanayama"]
    dx, dy = data["x_r"] - data["x"], data["y_r"] - data["y"]
    c, s = np.cos(data["theta"]), np.sin(data["theta"])
    np.testing.assert_allclose(data["x_e"], c * dx + s * dy, atol=1e-12)
    np.testing.assert_allclose(data["y_e"], -s * dx + c * dy, atol=1e-12)


@pytest.mark.parametrize("kind", sorted(LAWS))
def test_simulation_matches_error_ode(runs, kind):
    data = runs[kind]
    ref = track_error_ode(kind, {}, V_D, OMEGA_D, E0, data["t"])
    sim = np.stack([data["x_e"], data["y_e"], data["theta_e"]])
    assert np.max(np.abs(sim - ref)) < 1e-2


@pytest.mark.parametrize("kind", sorted(LAWS))
def test_errors_converge_by_t20(runs, kind):
    data = runs[kind]
    late = data["t"] >= 20.0
    for k in ("x_e", "y_e", "theta_e"):
        assert np.max(np.abs(data[k][late])) < 1e-2
        assert abs(data[k][-1]) < 1e-4
    # converged on the circle, at the reference's speed and turn rate
    assert data["u1"][-1] == pytest.approx(V_D, abs=1e-3)
    assert data["u2"][-1] == pytest.approx(OMEGA_D, abs=1e-3)


def test_paper_heading_lyapunov_never_increases(runs):
    V0 = 0.5 * runs["paper"]["theta_e"] ** 2
    assert np.all(np.diff(V0) <= 1e-12)


@pytest.mark.parametrize("kind", ["kanayama", "jiang-nijmeijer"])
def test_lyapunov_never_increases(runs, kind):
    V = lyapunov(kind, runs[kind])
    assert np.all(np.diff(V) <= 1e-9)
    assert V[-1] < 1e-8 * V[0]


def test_paper_lyapunov_value():
    data = simulate_tracking("paper", t_end=0.0)
    u2 = 0.8 * 1.0 + 0.5
    chi = 1.0 - (0.5 * math.sin(1.0) * u2 / (u2**2 + 0.05**2) + u2 * 0.8)
    V = lyapunov("paper", data)
    assert V.shape == (1,)
    assert V[0] == pytest.approx(0.5 * (1.0 + 0.64 + chi**2))


def test_rk4_vehicle_matches_arc(runs):
    rk = simulate_tracking("paper", method="rk4")
    for k in ("x", "y", "x_e", "y_e", "theta_e"):
        np.testing.assert_allclose(rk[k], runs["paper"][k], atol=1e-9)


def test_gains_override_and_validation():
    fast = simulate_tracking("paper", gains={"k1": 2.0}, t_end=2.0)
    # theta_e is exactly geometric: theta_e(k+1) = (1 - k1 dt) theta_e(k)
    np.testing.assert_allclose(fast["theta_e"], (1 - 2.0 * DT) ** np.arange(201), rtol=1e-9)
    with pytest.raises(ValueError):
        simulate_tracking("paper", gains={"kx": 1.0}, t_end=0.1)
    with pytest.raises(ValueError):
        simulate_tracking("pid", t_end=0.1)
