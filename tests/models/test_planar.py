"""The scalar 2-D helpers of ``models/planar.py`` against numpy and closed forms."""

import math

import numpy as np
import pytest

from baitball.models import planar

PI = math.pi


def same_angle(a, b, atol):
    return abs(math.cos(a) - math.cos(b)) <= atol and abs(math.sin(a) - math.sin(b)) <= atol


# ------------------------------------------------------------------- remainder


def test_remainder_is_numpy_remainder_bit_for_bit():
    rng = np.random.default_rng(0)
    a = np.concatenate([rng.uniform(-50, 50, 400), [0.0, -0.0, 2 * PI, -2 * PI, 1e-300,
                                                     -1e-300, 7.0, -7.0, 3 * PI]])
    for b in (2 * PI, -2 * PI, 3.5, -0.7, 1.0):
        for ai in a:
            want = np.remainder(ai, b)
            got = planar.remainder(float(ai), b)
            assert got == want and math.copysign(1, got) == math.copysign(1, want), (ai, b)


def test_remainder_takes_the_sign_of_the_divisor():
    assert planar.remainder(-1.0, 3.0) == 2.0
    assert planar.remainder(1.0, -3.0) == -2.0
    assert planar.remainder(7.5, 2.5) == 0.0
    assert math.copysign(1, planar.remainder(-7.5, 2.5)) == 1.0    # +0, the divisor's sign
    assert math.copysign(1, planar.remainder(7.5, -2.5)) == -1.0   # -0


# ------------------------------------------------------------------------ wrap


def test_wrap_half_open_interval():
    assert planar.wrap(PI) == -PI
    assert planar.wrap(-PI) == -PI
    assert planar.wrap(3 * PI) == pytest.approx(-PI)
    assert planar.wrap(3 * PI) < PI
    just_below = np.nextafter(PI, 0.0)
    assert planar.wrap(just_below) == just_below
    # just below -pi wraps to just below +pi or, rounded, to -pi: never to +pi
    w = planar.wrap(np.nextafter(-PI, -4.0))
    assert -PI <= w < PI


def test_wrap_range_and_same_angle():
    rng = np.random.default_rng(1)
    a = np.concatenate([
        rng.uniform(-50, 50, 2000),
        [PI, -PI, 3 * PI, -3 * PI, 0.0, -1e-17, 1e-17, 2 * PI, -2 * PI, 1e6, -1e6],
        np.nextafter(PI, 0) + np.array([0.0, -2 * PI, 2 * PI]),
        np.nextafter(-PI, 0) + np.array([0.0, 2 * PI, -2 * PI]),
        np.nextafter(-PI, -4.0) + np.array([0.0, 2 * PI, -2 * PI]),
    ])
    for ai in a:
        w = planar.wrap(float(ai))
        assert -PI <= w < PI, ai
        assert same_angle(w, ai, 1e-9 * max(1.0, abs(ai))), ai


def test_wrap_leaves_angles_in_range_unchanged_bit_for_bit():
    for a in np.linspace(-PI, np.nextafter(PI, 0.0), 1001):
        assert planar.wrap(float(a)) == a


def test_wrap_values():
    assert planar.wrap(0.5) == 0.5
    assert planar.wrap(2 * PI + 0.5) == pytest.approx(0.5, abs=1e-15)
    assert planar.wrap(-2 * PI - 0.5) == pytest.approx(-0.5, abs=1e-15)
    assert planar.wrap(PI + 0.25) == pytest.approx(-PI + 0.25, abs=1e-15)


# ------------------------------------------------------------------------ sinc


def test_sinc_at_zero_is_one():
    assert planar.sinc(0.0) == 1.0
    assert planar.sinc(-0.0) == 1.0


def test_sinc_is_numpys_bit_for_bit_and_sin_over_x():
    xs = np.concatenate([np.linspace(-20, 20, 801), [1e-300, -1e-300, 1e-8, 3.0, PI]])
    for x in xs:
        got = planar.sinc(float(x))
        assert got == np.sinc(x / PI), x
        if x != 0:
            assert got == pytest.approx(math.sin(x) / x, rel=1e-12, abs=1e-16)
    assert planar.sinc(PI) == pytest.approx(0.0, abs=1e-15)
    assert planar.sinc(0.7) == planar.sinc(-0.7)


# ------------------------------------------------------- norm, unit, clip, h


def test_norm_is_the_euclidean_length():
    assert planar.norm(3.0, 4.0) == 5.0
    assert planar.norm(0.0, 0.0) == 0.0
    assert planar.norm(-1.0, 1.0) == pytest.approx(math.sqrt(2.0))


def test_unit_direction_and_zero():
    assert planar.unit(0.0, 0.0) == (0.0, 0.0)
    assert planar.unit(3.0, -4.0) == pytest.approx((0.6, -0.8), rel=1e-15)
    rng = np.random.default_rng(2)
    for x, y in rng.normal(scale=5.0, size=(100, 2)):
        ux, uy = planar.unit(x, y)
        assert math.hypot(ux, uy) == pytest.approx(1.0, rel=1e-15)
        assert ux * y - uy * x == pytest.approx(0.0, abs=1e-12)   # parallel
        assert ux * x + uy * y > 0                                # same sense


def test_clip_keeps_short_vectors_and_scales_long_ones():
    assert planar.clip(0.3, -0.4, 1.0) == (0.3, -0.4)          # bit for bit
    assert planar.clip(0.6, 0.8, 1.0) == (0.6, 0.8)            # at the limit: unchanged
    assert planar.clip(3.0, 4.0, 2.0) == pytest.approx((1.2, 1.6), rel=1e-15)
    assert planar.clip(0.0, 0.0, 1.0) == (0.0, 0.0)
    assert planar.clip(0.0, 0.0, 0.0) == (0.0, 0.0)


def test_saturate_unit_is_identity_inside_and_unit_outside():
    assert planar.saturate_unit(0.3, 0.4) == (0.3, 0.4)
    assert planar.saturate_unit(0.6, 0.8) == (0.6, 0.8)
    assert planar.saturate_unit(6.0, -8.0) == pytest.approx((0.6, -0.8), rel=1e-15)
    assert planar.saturate_unit(0.0, 0.0) == (0.0, 0.0)


# ------------------------------------------------------------------------ sign


@pytest.mark.parametrize("v", [2.5, -0.1, 0.0, -0.0, np.inf, -np.inf, 1e-300, -1e-300])
def test_sign_is_numpys(v):
    assert planar.sign(v) == np.sign(v)


def test_sign_of_nan_is_nan():
    assert math.isnan(planar.sign(math.nan))


# ---------------------------------------------------------------- tie_direction


def test_tie_direction_unit_and_antisymmetric():
    for k in range(6):
        for l in range(6):
            if k == l:
                continue
            tx, ty = planar.tie_direction(k, l)
            sx, sy = planar.tie_direction(l, k)
            assert math.hypot(tx, ty) == pytest.approx(1.0, rel=1e-15)
            assert (tx, ty) == (-sx, -sy)


def test_tie_direction_spreads_one_agents_pairs():
    # the directions of one agent's pairs differ (golden-angle steps)
    dirs = [planar.tie_direction(0, l) for l in range(1, 12)]
    for i in range(len(dirs)):
        for j in range(i + 1, len(dirs)):
            assert math.hypot(dirs[i][0] - dirs[j][0], dirs[i][1] - dirs[j][1]) > 1e-3


# ------------------------------------------------------------- segment_distance


def brute_segment_distance(p0, p1, q0, q1, n=20001):
    s = np.linspace(0.0, 1.0, n)[:, None]
    p = np.asarray(p0) + s * (np.asarray(p1) - np.asarray(p0))
    q = np.asarray(q0) + s * (np.asarray(q1) - np.asarray(q0))
    return np.sqrt(((q - p) ** 2).sum(-1)).min()


def test_segment_distance_hand_cases():
    # both at rest: the distance
    assert planar.segment_distance(0.0, 0.0, 0.0, 0.0, 3.0, 4.0, 3.0, 4.0) == 5.0
    # q passes p at height 1
    assert planar.segment_distance(0.0, 0.0, 0.0, 0.0, -1.0, 1.0, 1.0, 1.0) == pytest.approx(1.0)
    # head-on crossing between the samples: they meet
    assert planar.segment_distance(0.0, 0.0, 2.0, 0.0, 2.0, 0.0, 0.0, 0.0) == pytest.approx(0.0)
    # moving apart: least at the start
    assert planar.segment_distance(0.0, 0.0, -1.0, 0.0, 1.0, 0.0, 2.0, 0.0) == 1.0
    # approaching but not reaching: least at the end
    assert planar.segment_distance(0.0, 0.0, 0.0, 0.0, 5.0, 0.0, 2.0, 0.0) == 2.0
    # same velocity: the distance stays
    assert planar.segment_distance(0.0, 0.0, 1.0, 1.0, 0.0, 2.0, 1.0, 3.0) == 2.0


def test_segment_distance_against_dense_sampling():
    rng = np.random.default_rng(3)
    for _ in range(200):
        p0, p1, q0, q1 = rng.uniform(-3, 3, (4, 2))
        got = planar.segment_distance(*p0, *p1, *q0, *q1)
        want = brute_segment_distance(p0, p1, q0, q1)
        assert got <= want + 1e-12
        assert got == pytest.approx(want, abs=1e-6)


def test_find_is_the_position_of_a_value_in_a_sorted_slice():
    rng = np.random.default_rng(7)
    a = np.unique(rng.integers(0, 60, 30))
    for lo, hi in ((0, a.size), (3, 17), (5, 5)):
        for v in range(-1, 62):
            hit = np.flatnonzero(a[lo:hi] == v)
            assert planar.find(a, lo, hi, v) == (lo + hit[0] if hit.size else -1)
