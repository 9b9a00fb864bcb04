"""The moving food of ``models/food.py``: the closed forms (linear, circle, waypoints)
against hand computations, and the random walk's reflection, obstacles and spread."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from baitball import world
from baitball.engine.params import record
from baitball.models import food as fd
from baitball.models import obstacles as ob

from worlds import circle, config, polygon, signed_distance, world_of

NO_PATH, NO_S = np.zeros((0, 2)), np.zeros(0)
SKIN, ARENA = 1e-3, 10.0


def at(kind, t, x0=(0.0, 0.0), v=(0.0, 0.0), c=(0.0, 0.0), radius=1.0, period=1.0,
       speed=1.0, loop=True, path=NO_PATH, s_at=NO_S):
    return fd.position(kind, *x0, *v, *c, radius, period, speed, loop, path, s_at, t)


# ------------------------------------------------------------------- static, linear


def test_static_stays_at_its_position():
    assert at(fd.STATIC, 123.0, x0=(6.0, 6.0), v=(1.0, 1.0)) == (6.0, 6.0)


def test_linear_is_x0_plus_v_t():
    assert at(fd.LINEAR, 4.0, x0=(1.0, 2.0), v=(0.5, -0.25)) == (3.0, 1.0)
    assert at(fd.LINEAR, 0.0, x0=(1.0, 2.0), v=(0.5, -0.25)) == (1.0, 2.0)
    assert at(fd.LINEAR, 300.0, x0=(6.0, 6.0), v=(-0.01, -0.02)) == pytest.approx((3.0, 0.0))


# ------------------------------------------------------------------------- circle


CIRC = dict(x0=(3.0, 4.0), c=(1.0, 1.0), radius=2.0, period=60.0)
BEARING = math.atan2(3.0, 2.0)          # of x0 from the centre


@settings(max_examples=200, deadline=None)
@given(t=st.floats(0.0, 1e4))
def test_circle_keeps_its_radius(t):
    x, y = at(fd.CIRCLE, t, **CIRC)
    assert math.hypot(x - 1.0, y - 1.0) == pytest.approx(2.0, abs=1e-12)


def test_circle_starts_at_the_bearing_of_x0_from_the_centre():
    x, y = at(fd.CIRCLE, 0.0, **CIRC)
    assert (x, y) == pytest.approx((1.0 + 2.0 * 2 / math.sqrt(13), 1.0 + 2.0 * 3 / math.sqrt(13)))


@pytest.mark.parametrize("t", [0.0, 7.5, 33.0, 59.0])
def test_circle_period_brings_it_back(t):
    assert at(fd.CIRCLE, t + 60.0, **CIRC) == pytest.approx(at(fd.CIRCLE, t, **CIRC), abs=1e-12)
    assert at(fd.CIRCLE, t + 600.0, **CIRC) == pytest.approx(at(fd.CIRCLE, t, **CIRC),
                                                             abs=1e-11)


@pytest.mark.parametrize("quarter", [1, 2, 3])
def test_circle_turns_counter_clockwise(quarter):
    """A quarter period later, the bearing is a quarter turn more (counter-clockwise)."""
    x, y = at(fd.CIRCLE, 15.0 * quarter, **CIRC)
    phi = BEARING + quarter * math.pi / 2
    assert (x, y) == pytest.approx((1.0 + 2.0 * math.cos(phi), 1.0 + 2.0 * math.sin(phi)),
                                   abs=1e-12)


def test_circle_from_its_centre_starts_at_angle_zero():
    assert at(fd.CIRCLE, 0.0, x0=(1.0, 1.0), c=(1.0, 1.0), radius=2.0, period=8.0) == \
        pytest.approx((3.0, 1.0))
    assert at(fd.CIRCLE, 2.0, x0=(1.0, 1.0), c=(1.0, 1.0), radius=2.0, period=8.0) == \
        pytest.approx((1.0, 3.0))


# ---------------------------------------------------------------------- waypoints


# from x0 = (0, 0) through (3, 0) to (3, 4): legs of 3 and 4 m, and 5 m back when looping
OPEN = ["food.position=[0, 0]", "food.motion.kind=waypoints",
        "food.motion.waypoints=[[3, 0], [3, 4]]", "food.motion.speed=0.5",
        "food.motion.loop=false"]
LOOP = OPEN[:-1] + ["food.motion.loop=true"]


def test_food_path_of_waypoints_starts_at_x0_and_loops_back_to_it():
    _, pts, s_at = world.food_path(config(overrides=OPEN))
    np.testing.assert_array_equal(pts, [[0, 0], [3, 0], [3, 4]])
    np.testing.assert_array_equal(s_at, [0, 3, 7])
    _, pts, s_at = world.food_path(config(overrides=LOOP))
    np.testing.assert_array_equal(pts, [[0, 0], [3, 0], [3, 4], [0, 0]])
    np.testing.assert_array_equal(s_at, [0, 3, 7, 12])
    W = world_of(overrides=LOOP)
    np.testing.assert_array_equal(W[ob.PATH], pts)
    np.testing.assert_array_equal(W[ob.PATHS], s_at)


def waypoint(overrides, t):
    W = world_of(overrides=overrides)
    loop = "food.motion.loop=true" in overrides
    return at(fd.WAYPOINTS, t, speed=0.5, loop=loop, path=W[ob.PATH], s_at=W[ob.PATHS])


@pytest.mark.parametrize("t, want", [(0.0, (0.0, 0.0)), (2.0, (1.0, 0.0)), (6.0, (3.0, 0.0)),
                                     (10.0, (3.0, 2.0)), (14.0, (3.0, 4.0)),
                                     (15.0, (3.0, 4.0)), (1e4, (3.0, 4.0))])
def test_waypoints_go_along_the_polyline_and_hold_at_the_last_point(t, want):
    """Arc length s = speed t = t / 2 along (0,0)-(3,0)-(3,4), held once past 7 m."""
    assert waypoint(OPEN, t) == pytest.approx(want, abs=1e-12)


@pytest.mark.parametrize("t, want", [(14.0, (3.0, 4.0)), (19.0, (1.5, 2.0)),
                                     (24.0, (0.0, 0.0)), (26.0, (1.0, 0.0)),
                                     (24.0 * 3 + 10.0, (3.0, 2.0))])
def test_waypoints_loop_back_to_x0_and_round_again(t, want):
    """The loop is 12 m (3 + 4 + 5), 24 s at 0.5 m/s; the leg back from (3, 4) to (0, 0)
    is halfway at s = 9.5 (t = 19)."""
    assert waypoint(LOOP, t) == pytest.approx(want, abs=1e-9)


def test_on_path_holds_at_both_ends():
    path, s_at = np.array([[0.0, 0.0], [3.0, 0.0], [3.0, 4.0]]), np.array([0.0, 3.0, 7.0])
    assert fd.on_path(path, s_at, -1.0) == (0.0, 0.0)
    assert fd.on_path(path, s_at, 8.0) == (3.0, 4.0)
    assert fd.on_path(path, s_at, 5.0) == pytest.approx((3.0, 2.0))
    assert fd.on_path(path[:1], s_at[:1], 5.0) == (0.0, 0.0)


def test_on_path_passes_a_repeated_point():
    path = np.array([[0.0, 0.0], [2.0, 0.0], [2.0, 0.0], [2.0, 2.0]])
    s_at = np.array([0.0, 2.0, 2.0, 4.0])
    assert fd.on_path(path, s_at, 2.0) == pytest.approx((2.0, 0.0))
    assert fd.on_path(path, s_at, 3.0) == pytest.approx((2.0, 1.0))


# -------------------------------------------------------------------------- moved


@pytest.mark.parametrize("motion", [
    ["food.motion.kind=linear", "food.motion.velocity=[-0.01, -0.02]"],
    ["food.motion.kind=circle", "food.motion.center=[3, 3]", "food.motion.radius=2",
     "food.motion.period=50"],
    LOOP,
], ids=["linear", "circle", "waypoints"])
def test_moved_is_the_closed_form_of_the_configuration(motion):
    cfg = config(overrides=motion)
    p, W = record(cfg), world.arrays(cfg)
    m, (x0, y0) = cfg.food.motion, cfg.food.position
    for t in (0.0, 1.3, 17.0, 250.0):
        want = fd.position(fd.__dict__[m.kind.upper()], x0, y0, *m.velocity, *m.center,
                           m.radius, m.period, m.speed, m.loop, W[ob.PATH], W[ob.PATHS], t)
        assert fd.moved(p, W, -1.0, -1.0, t, 0.3, 0.4) == want


def test_moved_static_stays_where_it_was():
    cfg = config()
    assert fd.moved(record(cfg), world.arrays(cfg), 2.5, -1.0, 10.0, 0.3, 0.4) == (2.5, -1.0)


def test_moved_random_walk_is_one_random_step():
    cfg = config(circle(0.0, 2.0, 1.0), overrides=["food.motion.kind=random-walk",
                                                    "food.motion.sigma=0.5"])
    p, W = record(cfg), world.arrays(cfg)
    R = ob.reach(1.0, 0.1, 1.3, SKIN)
    for n0, n1 in [(0.3, -1.2), (0.0, 2.0), (40.0, 1.0)]:
        assert fd.moved(p, W, 0.0, 0.5, 3.0, n0, n1) == \
            fd.random_step(W, 0.0, 0.5, 0.5, 0.1, n0, n1, ARENA, R, SKIN)


# -------------------------------------------------------------------- random walk


def step(W, fx, fy, sigma, n0, n1, dt=0.1, reach=1.001):
    return fd.random_step(W, fx, fy, sigma, dt, n0, n1, ARENA, reach, SKIN)


def test_random_step_is_sigma_sqrt_dt_times_the_normals():
    W = world_of()
    a = 0.2 * math.sqrt(0.1)
    assert step(W, 1.0, 2.0, 0.2, 0.5, -1.5) == pytest.approx((1.0 + 0.5 * a, 2.0 - 1.5 * a),
                                                              abs=1e-15)


def test_random_step_is_no_longer_than_the_reach():
    x, y = step(world_of(), 0.0, 0.0, 1.0, 300.0, 400.0, reach=0.5)
    assert (x, y) == pytest.approx((0.3, 0.4), abs=1e-15)


def test_random_step_reflects_at_the_arena_edges():
    a = 0.1 * math.sqrt(0.1)
    x, y = step(world_of(), 9.9, -9.95, 0.1, 0.3 / a, -0.2 / a)
    assert (x, y) == pytest.approx((9.8, -9.85), abs=1e-12)     # from (10.2, -10.15)
    x, y = step(world_of(), -9.9, 9.95, 0.1, -0.3 / a, 0.2 / a)
    assert (x, y) == pytest.approx((-9.8, 9.85), abs=1e-12)


def test_random_walk_stays_in_the_arena():
    W, rng = world_of(), np.random.default_rng(3)
    x, y = 9.5, -9.5
    for n0, n1 in rng.normal(size=(20000, 2)):
        x, y = step(W, x, y, 2.0, n0, n1)
        assert -ARENA <= x <= ARENA and -ARENA <= y <= ARENA, (x, y)


@pytest.mark.parametrize("obstacle", [circle(0.0, 0.0, 1.0),
                                      polygon((0, -1), (2, 1), (0, 3), (1, 1)),
                                      polygon((-2, 0), (2, 0), (2, 3), (0.1, 3), (0, 0.5),
                                              (-0.1, 3), (-2, 3))],
                         ids=["disc", "dart", "notched-block"])
def test_random_walk_stays_outside_obstacles(obstacle):
    """Steps from points within 0.5 m of the obstacle, and a walk of 20,000 steps by it:
    every end outside it, at least skin / 4 off (the slide's least clearance)."""
    cfg = config(obstacle)
    W, (o,) = world.arrays(cfg), world.obstacles(cfg)
    rng = np.random.default_rng(4)
    starts = [p for p in rng.uniform(-3.0, 4.0, size=(20000, 2))
              if SKIN / 4 <= signed_distance(o, *p) < 0.5]
    assert len(starts) > 1000
    for (fx, fy), (n0, n1) in zip(starts, rng.normal(size=(len(starts), 2))):
        x, y = step(W, fx, fy, 1.0, n0, n1)
        assert signed_distance(o, x, y) >= SKIN / 4 * (1 - 1e-9), ((fx, fy), (x, y))
    x, y, near = 0.05, 3.5, 0
    for n0, n1 in rng.normal(size=(20000, 2)):
        x, y = step(W, x, y, 1.0, n0, n1)
        d = signed_distance(o, x, y)
        assert d >= SKIN / 4 * (1 - 1e-9), (x, y, d)
        near += d < 0.3
    assert near > 100          # the walk did meet the obstacle


def test_random_step_displacement_has_standard_deviation_sigma_sqrt_dt():
    """20,000 independent steps from the arena's middle: each component's standard
    deviation within 3 % of sigma sqrt(dt), its mean within 4 standard errors of 0."""
    W, rng = world_of(), np.random.default_rng(5)
    sigma, dt = 0.3, 0.1
    normals = rng.normal(size=(20000, 2))
    d = np.array([fd.random_step(W, 0.0, 0.0, sigma, dt, n0, n1, ARENA, 1.001, SKIN)
                  for n0, n1 in normals])
    want = sigma * math.sqrt(dt)
    np.testing.assert_allclose(d.std(axis=0), want, rtol=0.03)
    assert np.all(np.abs(d.mean(axis=0)) < 4 * want / math.sqrt(len(d)))
    assert abs(np.corrcoef(d.T)[0, 1]) < 0.05
