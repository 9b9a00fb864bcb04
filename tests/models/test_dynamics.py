"""Unicycle kinematics (MODEL.md §1) against the closed-form circle."""

import math
from typing import get_args

import numpy as np
import pytest

from baitball.config import Vehicle
from baitball.engine.params import option
from baitball.models import dynamics

PI = math.pi


def circle(x0, y0, th0, u1, u2, t):
    """Closed-form unicycle pose for constant u1, u2 != 0."""
    x = x0 + (u1 / u2) * (math.sin(th0 + u2 * t) - math.sin(th0))
    y = y0 - (u1 / u2) * (math.cos(th0 + u2 * t) - math.cos(th0))
    return x, y, th0 + u2 * t


def same_angle(a, b, atol):
    return abs(math.cos(a) - math.cos(b)) <= atol and abs(math.sin(a) - math.sin(b)) <= atol


# ------------------------------------------------------------------ schema codes


@pytest.mark.parametrize("dt, h, n", [(0.1, 0.01, 10), (0.2, 0.01, 20), (0.025, 0.01, 3),
                                      (0.05, 0.01, 5), (0.1, 0.3, 1), (0.5, 0.5, 1),
                                      (0.1, 0.03, 4)])
def test_substeps_last_at_most_h(dt, h, n):
    assert dynamics.substeps(dt, h) == n
    assert dt / n <= h * (1 + 1e-9)


def test_integrator_codes_follow_the_schema():
    assert option("vehicle.integrator", "arc") == dynamics.ARC
    assert option("vehicle.integrator", "rk4") == dynamics.RK4
    assert dynamics.METHODS == get_args(Vehicle.model_fields["integrator"].annotation)


# ---------------------------------------------------------------------- saturate


@pytest.mark.parametrize("u1, u2, want", [
    (-1.0, -9.0, (0.0, -3.0)),     # no reversing; turn rate at -omega_max
    (0.0, -3.0, (0.0, -3.0)),
    (0.5, 0.1, (0.5, 0.1)),        # inside: unchanged
    (2.0, 3.0, (2.0, 3.0)),        # at the limits
    (7.0, 4.0, (2.0, 3.0)),
])
def test_saturate_bounds(u1, u2, want):
    assert dynamics.saturate(u1, u2, 2.0, 3.0) == want


# --------------------------------------------------------------------------- arc


def test_arc_equals_closed_form_circle():
    rng = np.random.default_rng(1)
    for _ in range(60):
        x0, y0 = rng.uniform(-5, 5, 2)
        th0 = rng.uniform(-PI, PI)
        u1 = rng.uniform(0.1, 2.0)
        u2 = rng.choice([-1, 1]) * rng.uniform(0.2, 3.0)
        for h in (0.01, 0.7, 3.0):
            x, y, th = dynamics.arc(x0, y0, th0, u1, u2, h)
            cx, cy, cth = circle(x0, y0, th0, u1, u2, h)
            assert x == pytest.approx(cx, abs=1e-12)
            assert y == pytest.approx(cy, abs=1e-12)
            assert same_angle(th, cth, 1e-12)
            assert -PI <= th < PI


def test_arc_repeated_steps_stay_on_the_circle():
    x, y, th = 0.3, -0.2, 0.4
    u1, u2, h = 0.5, 0.5, 0.1
    for _ in range(200):
        x, y, th = dynamics.arc(x, y, th, u1, u2, h)
    cx, cy, cth = circle(0.3, -0.2, 0.4, u1, u2, 200 * h)
    assert (x, y) == pytest.approx((cx, cy), abs=1e-11)
    assert same_angle(th, cth, 1e-11)


@pytest.mark.parametrize("u2", [0.0, 1e-12, -1e-12, 1e-300])
def test_arc_straight_line_and_tiny_turn_rate(u2):
    x0, y0, th0, u1, h = 1.0, 2.0, 0.7, 1.5, 2.0
    x, y, th = dynamics.arc(x0, y0, th0, u1, u2, h)
    # the deviation from the line is O(u1 h^2 u2): continuous in u2
    assert x == pytest.approx(x0 + u1 * h * math.cos(th0), abs=1e-10)
    assert y == pytest.approx(y0 + u1 * h * math.sin(th0), abs=1e-10)
    assert th == pytest.approx(th0 + u2 * h, abs=1e-15)


def test_arc_is_continuous_through_zero_turn_rate():
    pts = [dynamics.arc(0.0, 0.0, 0.3, 1.0, u2, 1.0) for u2 in np.linspace(-1e-6, 1e-6, 201)]
    p = np.array(pts)[:, :2]
    assert np.all(np.isfinite(p))
    assert np.max(np.abs(np.diff(p, axis=0))) < 1e-8


def test_arc_at_rest_and_turning_on_the_spot():
    assert dynamics.arc(1.0, -2.0, 0.5, 0.0, 0.0, 0.1) == (1.0, -2.0, 0.5)
    x, y, th = dynamics.arc(1.0, -2.0, 0.5, 0.0, 2.0, 0.1)
    assert (x, y) == (1.0, -2.0)
    assert th == pytest.approx(0.7, abs=1e-15)


def test_arc_heading_wraps_to_half_open_interval():
    # from just below pi, turning left by 0.2: lands at -pi + 0.1
    _, _, th = dynamics.arc(0.0, 0.0, PI - 0.1, 1.0, 2.0, 0.1)
    assert th == pytest.approx(-PI + 0.1, abs=1e-14)
    # landing on pi exactly gives -pi
    _, _, th = dynamics.arc(0.0, 0.0, PI - 0.5, 1.0, 0.5, 1.0)
    assert -PI <= th < PI and same_angle(th, PI, 1e-15)


# --------------------------------------------------------------------------- rk4


def test_rk4_heading_is_exact_and_straight_line_exact():
    x, y, th = dynamics.rk4(0.0, 0.0, 0.3, 1.0, 0.7, 0.1)
    assert th == pytest.approx(0.37, abs=1e-15)
    x, y, th = dynamics.rk4(1.0, 2.0, 0.7, 1.5, 0.0, 2.0)
    assert (x, y) == pytest.approx((1.0 + 3.0 * math.cos(0.7), 2.0 + 3.0 * math.sin(0.7)),
                                   abs=1e-14)
    assert th == 0.7


def test_rk4_agrees_with_arc_and_the_circle():
    rng = np.random.default_rng(2)
    h, steps = 1e-2, 500
    for _ in range(5):
        x0, y0 = rng.uniform(-1, 1, 2)
        th0 = rng.uniform(-PI, PI)
        u1 = rng.uniform(0.2, 1.5)
        u2 = rng.uniform(-2.0, 2.0)
        a = r = (x0, y0, th0)
        for _ in range(steps):
            a = dynamics.arc(*a, u1, u2, h)
            r = dynamics.rk4(*r, u1, u2, h)
        assert r[:2] == pytest.approx(a[:2], abs=1e-8)
        assert same_angle(r[2], a[2], 1e-8)
        cx, cy, _ = circle(x0, y0, th0, u1, u2, h * steps)
        assert a[:2] == pytest.approx((cx, cy), abs=1e-10)


def test_rk4_converges_at_fourth_order():
    # global error over a fixed time shrinks 16x when h halves
    x0, y0, th0, u1, u2, T = 0.2, -0.4, 0.9, 1.0, 2.5, 2.0
    cx, cy, _ = circle(x0, y0, th0, u1, u2, T)
    errs = []
    for n in (10, 20, 40):
        s = (x0, y0, th0)
        for _ in range(n):
            s = dynamics.rk4(*s, u1, u2, T / n)
        errs.append(math.hypot(s[0] - cx, s[1] - cy))
    assert errs[2] > 1e-12                      # not exact: a real order test
    for e_h, e_half in zip(errs, errs[1:]):
        assert 13.0 < e_h / e_half < 19.0, errs


# --------------------------------------------------------------------- integrate


def test_integrate_dispatches_on_the_method_code():
    args = (0.3, -1.2, 2.9, 0.8, -1.7, 0.05)
    assert dynamics.integrate(dynamics.ARC, *args) == dynamics.arc(*args)
    assert dynamics.integrate(dynamics.RK4, *args) == dynamics.rk4(*args)
    assert dynamics.arc(*args) != dynamics.rk4(*args)


# ------------------------------------------------------------------------ brake


@pytest.mark.parametrize("phi", [0.0, 0.5, 1.2])
def test_brake_holds_the_closing_speed_to_the_gap_over_t_brake(phi):
    # the other 0.5 m away at phi off the heading: u1 cos(phi) <= (d - clearance) / t
    d, c, t = 0.5, 0.15, 0.2
    ox, oy = d * math.cos(phi), d * math.sin(phi)
    u1 = dynamics.brake(5.0, 0.0, 0.0, 0.0, ox, oy, c, t)
    assert u1 * math.cos(phi) == pytest.approx((d - c) / t)
    # a slower vehicle is not held; one at or inside the clearance stops
    assert dynamics.brake(0.5, 0.0, 0.0, 0.0, ox, oy, c, t) == 0.5
    assert dynamics.brake(1.0, 0.0, 0.0, 0.0, 0.1 * ox, 0.1 * oy, c, t) == 0.0


@pytest.mark.parametrize("phi", [1.6, 2.0, math.pi])
def test_brake_lets_a_vehicle_pass_or_leave(phi):
    # the other abeam or behind: the vehicle does not close on it, whatever the distance
    ox, oy = 0.05 * math.cos(phi), 0.05 * math.sin(phi)
    assert dynamics.brake(1.0, 0.0, 0.0, 0.0, ox, oy, 0.15, 0.2) == 1.0


def test_two_vehicles_head_on_close_as_the_brake_s_exponential():
    # two vehicles flying at each other at v, each braked: while it binds the gap beyond
    # the clearance decays as exp(-2 t / t_brake), and it never goes below the clearance
    v, c, t_b, h = 1.0, 0.15, 0.2, 0.001
    xa, xb = 0.0, 2.0
    t, gaps = 0.0, []
    for _ in range(3000):
        ua = dynamics.brake(v, xa, 0.0, 0.0, xb, 0.0, c, t_b)
        ub = dynamics.brake(v, xb, 0.0, math.pi, xa, 0.0, c, t_b)
        xa, xb, t = xa + h * ua, xb - h * ub, t + h
        gaps.append((t, xb - xa))
    t_bind = (2.0 - c - v * t_b) / (2 * v)  # at full speed until the gap is v t_b
    for ti, g in gaps:
        assert g >= c
        if ti > t_bind + 0.05:
            want = c + v * t_b * math.exp(-2.0 * (ti - t_bind) / t_b)
            assert g == pytest.approx(want, rel=2e-2)


def test_wall_brake_holds_the_outward_speed_to_the_room_over_t_brake():
    A, t = 10.0, 0.2
    # 0.5 m from the east edge heading east: u1 <= 0.5 / t; at 60 deg off, / cos(60)
    assert dynamics.wall_brake(9.0, 9.5, 0.0, 0.0, A, t) == pytest.approx(0.5 / t)
    assert dynamics.wall_brake(9.0, 9.5, 0.0, math.pi / 3, A, t) == pytest.approx(
        0.5 / (t * 0.5))
    # in a corner both edges hold it; heading inward, or far from the edges, it is free
    assert dynamics.wall_brake(9.0, 9.9, 9.5, math.pi / 4, A, t) == pytest.approx(
        0.1 / (t * math.cos(math.pi / 4)))
    assert dynamics.wall_brake(1.0, 9.9, -9.9, 3 * math.pi / 4, A, t) == 1.0
    assert dynamics.wall_brake(1.0, 0.0, 0.0, 0.3, A, t) == 1.0
    # on or beyond an edge: no further out, but free to come back
    assert dynamics.wall_brake(1.0, 10.0, 0.0, 0.1, A, t) == 0.0
    assert dynamics.wall_brake(1.0, -10.3, 2.0, math.pi, A, t) == 0.0
    assert dynamics.wall_brake(1.0, -10.3, 2.0, 0.0, A, t) == 1.0


def test_a_vehicle_flying_at_an_edge_stops_short_of_it():
    # integrated in small steps straight at the east edge, held by the wall brake: it
    # comes as near as it likes and never reaches it
    x, h, t_b = 8.0, 0.01, 0.2
    for _ in range(1000):
        x += h * dynamics.wall_brake(1.0, x, 0.0, 0.0, 10.0, t_b)
        assert x < 10.0
    assert 10.0 - x < 1e-6
