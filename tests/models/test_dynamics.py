"""Unicycle kinematics against closed-form solutions."""

import numpy as np
import pytest

from baitball.models.dynamics import integrate, saturate, wrap


def circle(x0, y0, th0, u1, u2, t):
    """Closed-form unicycle pose for constant u1, u2 != 0."""
    x = x0 + (u1 / u2) * (np.sin(th0 + u2 * t) - np.sin(th0))
    y = y0 - (u1 / u2) * (np.cos(th0 + u2 * t) - np.cos(th0))
    return x, y, th0 + u2 * t


def same_angle(a, b, atol):
    return np.allclose(np.cos(a), np.cos(b), atol=atol) and np.allclose(
        np.sin(a), np.sin(b), atol=atol
    )


# --------------------------------------------------------------------- wrap


def test_wrap_range_and_identity():
    rng = np.random.default_rng(0)
    a = np.concatenate(
        [
            rng.uniform(-50, 50, 1000),
            [np.pi, -np.pi, 3 * np.pi, -3 * np.pi, 0.0, -1e-17, 1e-17, 2 * np.pi],
            np.nextafter(np.pi, 0) + np.array([0.0, -2 * np.pi]),
            np.nextafter(-np.pi, 0) + np.array([0.0, 2 * np.pi, -2 * np.pi]),
        ]
    )
    w = wrap(a)
    assert np.all(w >= -np.pi) and np.all(w < np.pi)
    assert same_angle(w, a, 1e-12)


def test_wrap_values():
    assert wrap(np.pi) == -np.pi
    assert wrap(-np.pi) == -np.pi
    assert wrap(0.5) == 0.5
    assert wrap(2 * np.pi + 0.5) == pytest.approx(0.5)
    assert wrap(-2 * np.pi - 0.5) == pytest.approx(-0.5)
    assert wrap(np.zeros((2, 3))).shape == (2, 3)


# ---------------------------------------------------------------- saturate


def test_saturate_bounds():
    u1 = np.array([-1.0, 0.0, 0.5, 2.0, 7.0])
    u2 = np.array([-9.0, -3.0, 0.1, 3.0, 4.0])
    s1, s2 = saturate(u1, u2, 2.0, 3.0)
    np.testing.assert_array_equal(s1, [0.0, 0.0, 0.5, 2.0, 2.0])
    np.testing.assert_array_equal(s2, [-3.0, -3.0, 0.1, 3.0, 3.0])


def test_saturate_broadcasts_per_agent_limits():
    u1 = np.full((4, 3), 5.0)
    u2 = np.full((4, 3), -5.0)
    s1, s2 = saturate(u1, u2, np.array([1.0, 2.0, 3.0]), np.array([0.5, 1.0, 1.5]))
    np.testing.assert_array_equal(s1, np.broadcast_to([1.0, 2.0, 3.0], (4, 3)))
    np.testing.assert_array_equal(s2, np.broadcast_to([-0.5, -1.0, -1.5], (4, 3)))


# ---------------------------------------------------------------- integrate


def test_arc_equals_closed_form_circle_batched():
    rng = np.random.default_rng(1)
    shape = (3, 4)
    pos = rng.uniform(-5, 5, shape + (2,))
    th = rng.uniform(-np.pi, np.pi, shape)
    u1 = rng.uniform(0.1, 2.0, shape)
    u2 = rng.choice([-1, 1], shape) * rng.uniform(0.2, 3.0, shape)
    for h in (0.01, 0.7, 3.0):
        p, t = integrate(pos, th, u1, u2, h, method="arc")
        x, y, tt = circle(pos[..., 0], pos[..., 1], th, u1, u2, h)
        assert p.shape == shape + (2,) and t.shape == shape
        np.testing.assert_allclose(p[..., 0], x, atol=1e-12)
        np.testing.assert_allclose(p[..., 1], y, atol=1e-12)
        assert same_angle(t, tt, 1e-12)
        assert np.all(t >= -np.pi) and np.all(t < np.pi)


def test_arc_repeated_steps_stay_on_the_circle():
    pos, th = np.array([0.3, -0.2]), 0.4
    u1, u2, h = 0.5, 0.5, 0.1
    for _ in range(200):
        pos, th = integrate(pos, th, u1, u2, h)
    x, y, tt = circle(0.3, -0.2, 0.4, u1, u2, 200 * h)
    np.testing.assert_allclose(pos, [x, y], atol=1e-11)
    assert same_angle(th, tt, 1e-11)


@pytest.mark.parametrize("u2", [0.0, 1e-12, -1e-12, 1e-300])
def test_arc_straight_line_and_tiny_turn_rate(u2):
    pos, th, u1, h = np.array([1.0, 2.0]), 0.7, 1.5, 2.0
    p, t = integrate(pos, th, u1, u2, h)
    straight = pos + u1 * h * np.array([np.cos(th), np.sin(th)])
    assert np.all(np.isfinite(p)) and np.isfinite(t)
    # the deviation from the line is O(u1 h^2 u2), i.e. continuous in u2
    np.testing.assert_allclose(p, straight, atol=1e-10)
    assert t == pytest.approx(th + u2 * h, abs=1e-15)


def test_arc_is_continuous_through_zero_turn_rate():
    u2 = np.linspace(-1e-6, 1e-6, 201)
    p, _ = integrate(np.zeros(2), 0.3, 1.0, u2, 1.0)
    assert np.all(np.isfinite(p))
    assert np.max(np.abs(np.diff(p, axis=0))) < 1e-8


def test_rk4_agrees_with_arc():
    rng = np.random.default_rng(2)
    n = 5
    pos0 = rng.uniform(-1, 1, (n, 2))
    th0 = rng.uniform(-np.pi, np.pi, n)
    u1 = rng.uniform(0.2, 1.5, n)
    u2 = rng.uniform(-2.0, 2.0, n)
    h, steps = 1e-2, 500
    pa, ta = pos0, th0
    pr, tr = pos0, th0
    for _ in range(steps):
        pa, ta = integrate(pa, ta, u1, u2, h, method="arc")
        pr, tr = integrate(pr, tr, u1, u2, h, method="rk4")
    np.testing.assert_allclose(pr, pa, atol=1e-8)
    assert same_angle(tr, ta, 1e-8)
    # and both against the closed form
    x, y, _ = circle(pos0[:, 0], pos0[:, 1], th0, u1, u2, h * steps)
    np.testing.assert_allclose(pa, np.stack([x, y], -1), atol=1e-10)


def test_integrate_never_nan_and_broadcasts_scalars():
    pos = np.zeros((2, 3, 2))
    p, t = integrate(pos, 0.0, np.array([0.0, 1.0, 2.0]), 0.0, 0.1, method="rk4")
    assert p.shape == (2, 3, 2) and t.shape == (2, 3)
    for method in ("arc", "rk4"):
        p, t = integrate(np.zeros(2), 0.0, 0.0, 0.0, 0.0, method=method)
        assert np.all(np.isfinite(p)) and np.isfinite(t)


def test_unknown_method():
    with pytest.raises(ValueError):
        integrate(np.zeros(2), 0.0, 1.0, 0.0, 0.1, method="euler")
