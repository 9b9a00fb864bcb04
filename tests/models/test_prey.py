"""Prey behaviour (MODEL.md §4.4-4.7): spacing, separation, foraging, evasion, hovering
and the one-hop alarm, each on hand-built cases against closed forms."""

import math

import numpy as np
import pytest

from baitball.config import Prey
from baitball.models import prey as prm
from baitball.models.planar import tie_direction
from baitball.models.spacing import spacing_separation

from neighbour_lists import csr

P = Prey()
R, R_C = P.r, P.r_c          # 1.0, 3.0


def terms(x, member=None, r=R, r_c=R_C, list_radius=None):
    """(delta_k, s_k) of every prey, as arrays (N, 2) each."""
    x = np.asarray(x, dtype=np.float64)
    member = np.ones(x.shape[0], np.bool_) if member is None else np.asarray(member, np.bool_)
    ptr, idx, dist = csr(x, max(r, r_c) + 1.0 if list_radius is None else list_radius)
    out = np.array([spacing_separation(k, x, ptr, idx, dist, member, r, r_c, r)
                    for k in range(x.shape[0])])
    return out[:, :2], out[:, 2:]


def u(v):
    v = np.asarray(v, float)
    return v / np.linalg.norm(v)


# ---------------------------------------------------------------- spacing, separation


@pytest.mark.parametrize("d", [0.3, 0.7, 1.0, 1.4, 2.5])
def test_pair_spacing_is_a_spring_of_rest_length_r(d):
    delta, sep = terms([[0.0, 0.0], [d, 0.0]])
    # closed form for two prey: delta_0 = (d - r) e_x, s_0 = -(r - d)^+ e_x
    np.testing.assert_allclose(delta[0], [d - R, 0.0], atol=1e-15)
    np.testing.assert_allclose(sep[0], [-max(R - d, 0.0), 0.0], atol=1e-15)
    np.testing.assert_allclose(delta[1], -delta[0], atol=1e-15)
    np.testing.assert_allclose(sep[1], -sep[0], atol=1e-15)


def test_spacing_is_zero_at_rest_length():
    # an equilateral triangle and a square's neighbours along the sides, all at r
    delta, sep = terms([[0.0, 0.0], [R, 0.0], [R / 2, R * math.sqrt(3) / 2]])
    np.testing.assert_allclose(delta, 0.0, atol=1e-15)
    np.testing.assert_allclose(sep, 0.0, atol=1e-15)     # the sides are r up to an ulp


def test_spacing_is_averaged_over_the_neighbourhood():
    # k at the origin, neighbours at 2 e_x, 0.5 e_y, 2.5 (-e_x): mean of (d - r) u
    delta, _ = terms([[0.0, 0.0], [2.0, 0.0], [0.0, 0.5], [-2.5, 0.0]])
    want = ((2.0 - R) * np.array([1, 0]) + (0.5 - R) * np.array([0, 1])
            + (2.5 - R) * np.array([-1, 0])) / 3
    np.testing.assert_allclose(delta[0], want, atol=1e-15)


def test_separation_is_summed_not_averaged():
    # four close neighbours at distances 0.5, 0.6, 0.8, 0.9 in four directions
    nb = [(0.5, 0.0), (0.0, 0.6), (-0.8, 0.0), (0.6 * 0.9, 0.8 * 0.9)]
    _, sep = terms([[0.0, 0.0]] + nb)
    want = -sum((R - math.hypot(*p)) * u(p) for p in nb)
    np.testing.assert_allclose(sep[0], want, atol=1e-15)
    # four on one side push four times as hard as one
    one = terms([[0.0, 0.0], [0.5, 0.0]])[1][0]
    four = terms([[0.0, 0.0]] + [[0.5, 0.0]] * 4)[1][0]
    np.testing.assert_allclose(four, 4 * one, atol=1e-15)


def test_out_of_range_neighbours_are_ignored():
    # beyond r_c: no spacing; beyond r: no separation (lists reach farther)
    delta, sep = terms([[0.0, 0.0], [R_C + 0.5, 0.0]], list_radius=R_C + 2.0)
    assert np.all(delta == 0) and np.all(sep == 0)
    # exactly at r_c the spring holds; at r the separation is zero
    delta, _ = terms([[0.0, 0.0], [R_C, 0.0]])
    np.testing.assert_allclose(delta[0], [R_C - R, 0.0], atol=1e-15)


def test_separation_covers_non_members_spacing_does_not():
    # prey 1 (escaped, not a member of the network) is close to prey 0
    x = [[0.0, 0.0], [0.4, 0.0], [0.0, 2.0]]
    delta, sep = terms(x, member=[True, False, True])
    np.testing.assert_allclose(delta[0], [0.0, 2.0 - R], atol=1e-15)    # only prey 2
    np.testing.assert_allclose(sep[0], [-(R - 0.4), 0.0], atol=1e-15)   # prey 1 pushes
    # the non-member itself has no spring but is pushed away too
    np.testing.assert_array_equal(delta[1], [0.0, 0.0])
    np.testing.assert_allclose(sep[1], [R - 0.4, 0.0], atol=1e-15)


def test_coincident_prey_are_pushed_apart_along_tie_directions():
    delta, sep = terms(np.zeros((4, 2)))
    assert np.isfinite(delta).all() and np.isfinite(sep).all()
    for k in range(4):
        want = -sum(R * np.array(tie_direction(k, l)) for l in range(4) if l != k)
        np.testing.assert_allclose(sep[k], want, atol=1e-15)
    np.testing.assert_allclose(sep.sum(axis=0), 0.0, atol=1e-14)   # antisymmetric pairs
    # the pushes differ, so the stack spreads
    for i in range(4):
        for j in range(i + 1, 4):
            assert np.linalg.norm(sep[i] - sep[j]) > 1e-3


def test_spacing_equilibrium_is_at_distance_r():
    # integrate x' = gamma (delta + s) for a pair and a triangle, from close and far
    for x0 in ([[0.0, 0.0], [0.2, 0.0]], [[0.0, 0.0], [2.6, 0.3]],
               [[0.0, 0.0], [0.3, 0.0], [0.1, 0.4]]):
        x = np.array(x0, float)
        for _ in range(4000):
            delta, sep = terms(x)
            x = x + 0.01 * P.gamma * (delta + sep)
        d = np.sqrt(((x[:, None] - x[None]) ** 2).sum(-1))[np.triu_indices(len(x), 1)]
        np.testing.assert_allclose(d, R, atol=1e-6)


# ---------------------------------------------------------------- foraging


def test_forage_saturated_approach_alignment_and_push():
    # inside the unit ball h is linear: v = lambda (w - x) + beta v^g + push
    v = prm.forage(1.0, 1.0, 1.3, 0.6, 0.2, -0.1, 0.05, 0.1, 1.0, 0.3, 10.0)
    assert v == pytest.approx((0.3 + 0.06 + 0.05, -0.4 - 0.03 + 0.1), rel=1e-14)
    # far from the estimate: the approach term is a unit vector
    v = prm.forage(0.0, 0.0, 30.0, 40.0, 0.0, 0.0, 0.0, 0.0, 0.5, 0.3, 10.0)
    assert v == pytest.approx((0.3, 0.4), rel=1e-14)


def test_forage_clipped_to_v_max():
    v = prm.forage(0.0, 0.0, 10.0, 0.0, 2.0, 0.0, 1.0, 0.0, 1.0, 0.3, P.v_max)
    assert v == pytest.approx((P.v_max, 0.0), rel=1e-15)
    v = prm.forage(0.0, 0.0, 0.0, 10.0, 0.0, 0.0, 3.0, 0.0, 1.0, 0.0, 2.0)
    assert v == pytest.approx(tuple(2.0 * u([3.0, 1.0])), rel=1e-15)


def test_push_weighs_spacing_and_separation_apart():
    assert prm.push(0.2, -0.1, 0.3, 0.4, 1.5, 2.0) == pytest.approx((0.9, 0.65), rel=1e-15)
    assert prm.push(0.2, -0.1, 0.3, 0.4, 0.0, 0.0) == (0.0, 0.0)


# ---------------------------------------------------------------- evasion


def evade(xk, threats, ids, vel, push=(0.0, 0.0), lambda_e=P.lambda_e, eta=P.eta,
          v_max=100.0, q0=0, q1=None):
    threats = np.asarray(threats, dtype=np.float64).reshape(-1, 2)
    ids = np.asarray(ids, dtype=np.int64)
    vel = np.asarray(vel, dtype=np.float64).reshape(-1, 2)
    q1 = threats.shape[0] if q1 is None else q1
    return np.array(prm.evade(xk[0], xk[1], threats, ids, q0, q1, vel, push[0], push[1],
                              lambda_e, eta, v_max))


def test_evasion_points_away_from_a_single_threat():
    rng = np.random.default_rng(1)
    for _ in range(20):
        xk, xp, vp = rng.uniform(-3, 3, (3, 2))
        # no fountain share: straight away, at lambda_e
        v = evade(xk, [xp], [0], [vp], eta=0.0)
        np.testing.assert_allclose(v, P.lambda_e * u(xk - xp), rtol=1e-13)


def test_fountain_side_follows_the_sign_rule():
    # predator at the origin moving +x; prey ahead-left at (1, 0.2): c = +1, it dodges
    # further left (+y): v = lambda_e u(e + eta e^perp)
    e = u([1.0, 0.2])
    v = evade((1.0, 0.2), [(0.0, 0.0)], [0], [(1.0, 0.0)])
    np.testing.assert_allclose(v, P.lambda_e * u(e + P.eta * np.array([-e[1], e[0]])),
                               rtol=1e-13)
    assert v[1] > e[1] * np.linalg.norm(v)
    # the mirrored prey (ahead-right) dodges right: c = -1
    v2 = evade((1.0, -0.2), [(0.0, 0.0)], [0], [(1.0, 0.0)])
    np.testing.assert_allclose(v2, v * [1, -1], rtol=1e-13)
    # the predator moving the other way flips the side for the same prey
    v3 = evade((1.0, 0.2), [(0.0, 0.0)], [0], [(-1.0, 0.0)])
    np.testing.assert_allclose(v3, P.lambda_e * u(e - P.eta * np.array([-e[1], e[0]])),
                               rtol=1e-13)
    # a predator at rest gives no side: c = sign(0) = 0
    v4 = evade((1.0, 0.2), [(0.0, 0.0)], [0], [(0.0, 0.0)])
    np.testing.assert_allclose(v4, P.lambda_e * e, rtol=1e-13)


def test_fountain_side_sign_rule_random():
    rng = np.random.default_rng(2)
    for _ in range(50):
        xk, xp, vp = rng.uniform(-3, 3, (3, 2))
        a = xk - xp
        e = a / (a @ a)                           # u(x_k - x_p)/||x_k - x_p||
        c = np.sign(e @ np.array([-vp[1], vp[0]]))
        want = P.lambda_e * u(e + P.eta * c * np.array([-e[1], e[0]]))
        np.testing.assert_allclose(evade(xk, [xp], [0], [vp]), want, rtol=1e-12)


def test_evasion_sums_threats_weighted_by_closeness():
    # the near one at distance 1 (east), the far one at 3 (north), no fountain share
    v = evade((0.0, 0.0), [(1.0, 0.0), (0.0, 3.0)], [0, 1], np.zeros((2, 2)), eta=0.0)
    e = np.array([-1.0, 0.0]) / 1.0 + np.array([0.0, -1.0]) / 3.0
    np.testing.assert_allclose(v, P.lambda_e * u(e), rtol=1e-14)


def test_nearest_threat_decides_the_side():
    # the list slice [1:3] holds predators 2 (far, moving -x) and 0 (near, moving +x)
    threats = [(50.0, 50.0), (-3.0, 0.5), (0.5, 1.0)]
    ids = [1, 2, 0]
    vel = [(1.0, 0.0), (0.0, 7.0), (-1.0, 0.0)]
    xk = np.array([1.0, 1.2])
    v = evade(xk, threats, ids, vel, q0=1, q1=3)
    e = sum(u(xk - np.array(p)) / np.linalg.norm(xk - np.array(p)) for p in threats[1:])
    c = np.sign(e @ np.array([-0.0, 1.0]))        # predator 0's velocity (1, 0)
    assert c != np.sign(e @ np.array([0.0, -1.0]))
    np.testing.assert_allclose(v, P.lambda_e * u(e + P.eta * c * np.array([-e[1], e[0]])),
                               rtol=1e-13)


def test_evasion_adds_the_push_and_clips():
    v = evade((1.0, 0.0), [(0.0, 0.0)], [0], [(0.0, 0.0)], push=(0.0, 1.0))
    np.testing.assert_allclose(v, [P.lambda_e, 1.0], rtol=1e-14)
    v = evade((1.0, 0.0), [(0.0, 0.0)], [0], [(0.0, 0.0)], push=(0.0, 1.0), v_max=1.0)
    np.testing.assert_allclose(v, u([P.lambda_e, 1.0]), rtol=1e-14)


# ---------------------------------------------------------------- hovering

EDGE = 10.0 + 0.5   # arena + escape band


def nearest_on_square(p, edge):
    """Nearest point of the square's boundary, by the four sides."""
    best, dmin = None, np.inf
    for side in range(4):
        c = np.clip(p, -edge, edge)
        if side == 0:
            c[0] = edge
        elif side == 1:
            c[0] = -edge
        elif side == 2:
            c[1] = edge
        else:
            c[1] = -edge
        d = np.linalg.norm(p - c)
        if d < dmin:
            best, dmin = c, d
    return best


@pytest.mark.parametrize("x, target", [
    ((10.2, 3.0), (10.5, 3.0)),          # in the band: out to the line
    ((0.0, 10.01), (0.0, 10.5)),
    ((11.0, -3.0), (10.5, -3.0)),        # beyond it: back in
    ((10.2, 10.4), (10.2, 10.5)),        # near the corner: the nearer side
    ((-10.6, -10.8), (-10.5, -10.5)),    # beyond the corner: the corner
])
def test_hover_targets_the_nearest_point_of_the_band(x, target):
    v = prm.hover(x[0], x[1], EDGE, 0.0, 0.0, 1.0, 100.0)
    np.testing.assert_allclose(np.array(x) + np.array(v), target, atol=1e-14)


def test_hover_target_against_the_four_sides():
    rng = np.random.default_rng(3)
    n = 0
    while n < 200:
        p = rng.uniform(-12.0, 12.0, 2)
        if np.all(np.abs(p) <= 10.0) or abs(abs(p[0]) - abs(p[1])) < 1e-9:
            continue
        n += 1
        v = np.array(prm.hover(p[0], p[1], EDGE, 0.0, 0.0, 1.0, 100.0))
        z = nearest_on_square(p, EDGE) - p
        # saturated approach: z inside the unit ball, u(z) outside
        np.testing.assert_allclose(v, z if np.linalg.norm(z) <= 1 else u(z), atol=1e-13)


def test_hover_adds_separation_and_clips():
    v = prm.hover(12.0, 0.0, EDGE, 0.0, 1.0, 0.8, 100.0)
    np.testing.assert_allclose(v, [-0.8, 1.0], atol=1e-15)
    v = prm.hover(12.0, 0.0, EDGE, 0.0, 1.0, 0.8, 0.5)
    np.testing.assert_allclose(v, 0.5 * u([-0.8, 1.0]), atol=1e-15)


# ---------------------------------------------------------------- one-hop alarm


def alarm(k, x, detects, member=None, r_c=1.5, list_radius=2.5):
    """``alarm_sources`` of prey ``k``; ``detects[l]``: the predators prey ``l`` sees."""
    x = np.asarray(x, dtype=np.float64)
    N = x.shape[0]
    member = np.ones(N, np.bool_) if member is None else np.asarray(member, np.bool_)
    ptr, idx, dist = csr(x, list_radius)
    dptr = np.cumsum([0] + [len(d) for d in detects]).astype(np.int64)
    dp = np.array([p for d in detects for p in sorted(d)] or [0], dtype=np.int64)
    NP = 5
    best = np.full(NP, np.inf)
    src = np.full(NP, -1, dtype=np.int64)
    heard = np.full(NP, -7, dtype=np.int64)
    nh = prm.alarm_sources(k, member, ptr, idx, dist, r_c, dptr, dp, best, src, heard)
    return heard[:nh].tolist(), src.tolist(), best


LINE = [[0.0, 0.0], [1.0, 0.0], [2.0, 0.0], [9.0, 0.0]]


def test_one_hop_alarm_reaches_neighbours_only():
    detects = [[], [], [0], []]        # only prey 2 sees predator 0
    # prey 0: prey 2 is listed (2 m) but beyond r_c = 1.5: two hops, nothing heard
    assert alarm(0, LINE, detects)[:2] == ([], [-1] * 5)
    heard, src, best = alarm(1, LINE, detects)
    assert heard == [0] and src[0] == 2 and best[0] == 1.0
    heard, src, best = alarm(2, LINE, detects)   # k itself is in N_k
    assert heard == [0] and src[0] == 2 and best[0] == 0.0
    assert alarm(3, LINE, detects)[0] == []      # alone


def test_alarm_source_is_the_nearest_detecting_neighbour():
    x = [[0.0, 0.0], [1.0, 0.0], [1.6, 0.0]]
    detects = [[3], [], [1, 3]]        # prey 0 sees predator 3; prey 2 sees 1 and 3
    heard, src, best = alarm(1, x, detects)
    assert heard == [1, 3]             # ascending although predator 3 was heard first
    assert src[1] == 2 and src[3] == 2
    assert best[1] == pytest.approx(0.6) and best[3] == pytest.approx(0.6)
    assert src[0] == src[2] == src[4] == -1
    # a tie in distance goes to the lower index
    heard, src, _ = alarm(1, [[0.0, 0.0], [1.0, 0.0], [2.0, 0.0]], [[3], [], [3]])
    assert heard == [3] and src[3] == 0


def test_non_members_neither_hear_nor_relay():
    detects = [[], [], [0], []]
    assert alarm(1, LINE, detects, member=[True, True, False, True])[0] == []
    assert alarm(1, LINE, detects, member=[True, False, True, True])[0] == []


@pytest.mark.parametrize("t_alarm, dt, steps", [(0.3, 0.1, 3), (0.5, 0.1, 5),
                                                (0.25, 0.05, 5), (0.0, 0.1, 1)])
def test_alarm_lives_t_alarm(t_alarm, dt, steps):
    # heard once at step 0: a live threat for t_alarm / dt steps, the hearing included
    ttl = prm.alarm_memory(0.0, True, t_alarm, dt)
    assert ttl == t_alarm
    live = [prm.alarm_live(ttl, True)]
    for _ in range(10):
        ttl = prm.alarm_memory(ttl, False, t_alarm, dt)
        assert ttl >= 0.0
        live.append(prm.alarm_live(ttl, False))
    assert live == [True] * steps + [False] * (11 - steps)


def test_alarm_memory_refreshed_when_heard_again():
    assert prm.alarm_memory(0.05, True, 0.3, 0.1) == 0.3
    assert prm.alarm_memory(0.25, False, 0.3, 0.1) == pytest.approx(0.15)
    assert prm.alarm_memory(0.05, False, 0.3, 0.1) == 0.0
    assert prm.alarm_live(0.0, True)
