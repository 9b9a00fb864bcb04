"""The prey's plug-in schooling and escape rules (models/schooling.py,
docs/strategies.md), each on hand-built cases taken from its source."""

import math

import numpy as np
import pytest
from scipy.stats import norm as normal

from baitball.config import Predators, Prey, load_config
from baitball.engine.params import option, record
from baitball.models import prey as prm
from baitball.models import schooling as sc

from neighbour_lists import csr

PR, PD = Prey(), Predators()
VMAX = PR.v_max                                   # 1.0
DT = 0.1                                          # the paper preset's sim.dt
NO_GOAL = ["prey.lambda=0"]                       # isolates the social rule


def u(v):
    v = np.asarray(v, float)
    return v / np.linalg.norm(v)


def angle(v):
    return math.degrees(math.atan2(v[1], v[0]))


def school(strategy, x, vel, k=0, threats=(), pred_vel=None, food=(0.0, 0.0), xi=0.0,
           push=(0.0, 0.0), vg=(0.0, 0.0), sets=()):
    """``schooling.velocity`` of prey ``k`` among ``x`` (all members) flying ``vel``,
    knowing the predators at ``threats`` (moving at ``pred_vel``)."""
    p = record(load_config("paper", overrides=[f"prey.strategy={strategy}", *sets]))
    x, vel = np.asarray(x, float), np.asarray(vel, float)
    ptr, idx, dist = csr(x, max(PR.r_c, PR.r))
    member = np.ones(x.shape[0], np.bool_)
    th = np.asarray(threats, float).reshape(-1, 2)
    ids = np.arange(th.shape[0], dtype=np.int64)
    pv = np.zeros((max(th.shape[0], 1), 2)) if pred_vel is None \
        else np.asarray(pred_vel, float).reshape(-1, 2)
    return np.array(sc.velocity(p, k, x, vel, ptr, idx, dist, member, th, ids, 0,
                                th.shape[0], pv, food[0], food[1], vg[0], vg[1], push[0],
                                push[1], xi))


def test_codes_follow_the_schema():
    for name, code in (("paper", sc.PAPER), ("couzin", sc.COUZIN), ("vicsek", sc.VICSEK),
                       ("boids", sc.BOIDS), ("domenici", sc.DOMENICI)):
        assert option("prey.strategy", name) == code
    assert [sc.draws(c) for c in range(5)] == [False, True, True, False, False]


# ----------------------------------------------------------------------- the goal [R]


def test_goal_is_the_food_attraction_without_a_threat():
    th = np.zeros((0, 2))
    ids = np.zeros(0, dtype=np.int64)
    g = sc.goal(0.0, 0.0, 0.3, 0.4, th, ids, 0, 0, np.zeros((1, 2)), 2.0, 1.0, VMAX)
    np.testing.assert_allclose(g, [0.6, 0.8], atol=1e-15)          # lambda h(w - x)
    g = sc.goal(0.0, 0.0, 3.0, 4.0, th, ids, 0, 0, np.zeros((1, 2)), 2.0, 1.0, VMAX)
    np.testing.assert_allclose(g, [1.2, 1.6], atol=1e-15)          # saturated


def test_goal_evades_the_nearest_threats_predicted_point():
    # Reynolds' evade: flee x_p + v_p T, T = |x_p - x_k| / v_max (the prey's)
    th = np.array([[5.0, 5.0], [2.0, 0.0]])
    pv = np.array([[0.0, 0.0], [0.0, 1.3]])
    g = sc.goal(0.0, 0.0, 9.0, 9.0, th, np.array([0, 1]), 0, 2, pv, 1.0, 0.7, VMAX)
    np.testing.assert_allclose(g, 0.7 * u(-np.array([2.0, 1.3 * 2.0])), atol=1e-15)


def test_heading_from_the_velocity_else_the_goal():
    assert sc.heading(0.0, 2.0, 1.0, 0.0, 1e-6) == (0.0, 1.0)
    assert sc.heading(0.0, 0.0, 0.0, 3.0, 1e-6) == (0.0, 1.0)
    assert sc.heading(0.0, 0.0, 0.0, 0.0, 1e-6) == (1.0, 0.0)


# ---------------------------------------------------------------- Couzin 2002 [I]

FAST = NO_GOAL + ["prey.couzin.theta=36000"]      # no turn limit within a step


def test_couzin_defaults_are_the_sources():
    c = PR.couzin
    assert (c.r_r, c.alpha, c.theta, c.sigma) == (1.0, 270.0, 40.0, 0.05)
    assert c.r_a <= max(PR.r_c, PR.r)


def test_couzin_turns_away_from_a_neighbour_in_its_zone_of_repulsion():
    # heading +x, a neighbour ahead-left in the zor: d = -u(r_ij)
    x = [[0.0, 0.0], [0.5, 0.3]]
    v = school("couzin", x, [[1.0, 0.0], [1.0, 0.0]], sets=FAST)
    np.testing.assert_allclose(v, VMAX * u([-0.5, -0.3]), atol=1e-14)


def test_couzin_repulsion_takes_priority_over_orientation_and_attraction():
    x = [[0.0, 0.0], [0.5, 0.3], [1.5, 0.0], [0.0, 2.5]]
    vel = [[1.0, 0.0], [1.0, 0.0], [0.0, 1.0], [0.0, 1.0]]
    v = school("couzin", x, vel, sets=FAST)
    np.testing.assert_allclose(v, VMAX * u([-0.5, -0.3]), atol=1e-14)


def test_couzin_ignores_a_neighbour_in_its_blind_angle():
    # alpha = 270: the 90 deg behind are blind. Behind, in the zor: the heading is kept
    v = school("couzin", [[0.0, 0.0], [-0.5, 0.0]], [[1.0, 0.0], [1.0, 0.0]], sets=FAST)
    np.testing.assert_allclose(v, [VMAX, 0.0], atol=1e-15)
    # at 130 deg off the heading it is seen (alpha / 2 = 135), at 140 not
    for off, seen in ((130.0, True), (140.0, False)):
        a = math.radians(off)
        x = [[0.0, 0.0], [0.5 * math.cos(a), 0.5 * math.sin(a)]]
        v = school("couzin", x, [[1.0, 0.0], [1.0, 0.0]], sets=FAST)
        want = VMAX * -u(x[1]) if seen else [VMAX, 0.0]
        np.testing.assert_allclose(v, want, atol=1e-14)
    # with a full field of perception nothing is blind
    a = math.radians(150.0)
    x = [[0.0, 0.0], [0.5 * math.cos(a), 0.5 * math.sin(a)]]
    v = school("couzin", x, [[1.0, 0.0], [1.0, 0.0]], sets=FAST)
    np.testing.assert_allclose(v, [VMAX, 0.0], atol=1e-15)
    v = school("couzin", x, [[1.0, 0.0], [1.0, 0.0]], sets=FAST + ["prey.couzin.alpha=360"])
    assert angle(v) == pytest.approx(-30.0, abs=1e-12)


@pytest.mark.parametrize("heading", [0.0, 4.0, 5.0, 10.0, 30.0])
def test_couzin_with_a_full_field_of_perception_sees_straight_behind(heading):
    # alpha = 360: no blind sector. A neighbour straight behind, in the zoo, flying +y:
    # the prey aligns with it, whatever its own heading (at 4, 5, 10 deg the cosine of
    # the bearing rounds below cos(180 deg) = -1)
    a = math.radians(heading)
    h = [math.cos(a), math.sin(a)]
    x = [[0.0, 0.0], [-1.5 * h[0], -1.5 * h[1]]]
    v = school("couzin", x, [h, [0.0, 1.0]], sets=FAST + ["prey.couzin.alpha=360"])
    np.testing.assert_allclose(v, [0.0, VMAX], atol=1e-15)


def test_couzin_aligns_in_the_zone_of_orientation_and_closes_in_the_zone_of_attraction():
    # zoo only: d = sum u(v_j)
    x = [[0.0, 0.0], [1.5, 0.0], [0.0, 1.5]]
    vel = [[1.0, 0.0], [0.0, 2.0], [0.0, 0.5]]
    np.testing.assert_allclose(school("couzin", x, vel, sets=FAST), [0.0, VMAX], atol=1e-15)
    # zoa only: d = sum u(r_ij)
    x = [[0.0, 0.0], [2.5 * 0.5, 2.5 * math.sqrt(3) / 2]]
    v = school("couzin", x, [[1.0, 0.0], [-1.0, 0.0]], sets=FAST)
    assert angle(v) == pytest.approx(60.0, abs=1e-12)
    # both: d = (d_o + d_a) / 2
    x = [[0.0, 0.0], [0.0, 1.5], [2.5, 0.0]]
    vel = [[1.0, 0.0], [0.0, -1.0], [0.0, 1.0]]
    v = school("couzin", x, vel, sets=FAST)
    assert angle(v) == pytest.approx(-45.0, abs=1e-12)
    # beyond r_a, nobody: the heading is kept
    v = school("couzin", [[0.0, 0.0], [0.0, 2.99]], [[1.0, 0.0], [1.0, 0.0]],
               sets=FAST + ["prey.couzin.r_a=2.9"])
    np.testing.assert_allclose(v, [VMAX, 0.0], atol=1e-15)


def test_couzin_turn_is_limited_to_theta_dt():
    # the zor asks for a U-turn; the prey turns by theta dt = 4 deg, at speed v_max
    x = [[0.0, 0.0], [0.5, 0.01]]
    v = school("couzin", x, [[1.0, 0.0], [1.0, 0.0]], sets=NO_GOAL)
    assert angle(v) == pytest.approx(-PR.couzin.theta * DT, abs=1e-12)
    assert np.linalg.norm(v) == pytest.approx(VMAX, abs=1e-15)
    # a turn smaller than the limit is taken whole
    a = math.radians(2.0)
    x = [[0.0, 0.0], [2.5 * math.cos(a), 2.5 * math.sin(a)]]
    v = school("couzin", x, [[1.0, 0.0], [1.0, 0.0]], sets=NO_GOAL)
    assert angle(v) == pytest.approx(2.0, abs=1e-12)


def test_couzin_noise_adds_to_the_desired_direction():
    v = school("couzin", [[0.0, 0.0]], [[1.0, 0.0]], xi=1.5, sets=FAST)
    assert math.radians(angle(v)) == pytest.approx(PR.couzin.sigma * 1.5, abs=1e-14)


def test_couzin_goal_is_added_to_the_social_direction():
    # no neighbour (d = h = +x), food straight up: u(d) + lambda h(w - x) at 45 deg
    v = school("couzin", [[0.0, 0.0]], [[1.0, 0.0]], food=(0.0, 10.0),
               sets=["prey.couzin.theta=36000"])
    assert angle(v) == pytest.approx(45.0, abs=1e-12)


# ---------------------------------------------------------------- Vicsek 1995 [V/I/R]


def test_vicsek_aligns_with_the_neighbours_mean_heading_itself_included():
    # self +x, two neighbours +y within r: atan2(2, 1); a third beyond r ignored
    x = [[0.0, 0.0], [0.5, 0.0], [0.0, -0.6], [0.0, 1.2]]
    vel = [[0.3, 0.0], [0.0, 1.0], [0.0, 0.2], [-1.0, 0.0]]
    v = school("vicsek", x, vel, sets=NO_GOAL)
    np.testing.assert_allclose(v, VMAX * u([1.0, 2.0]), atol=1e-15)
    # a neighbour at rest has no heading
    v = school("vicsek", x[:2], [[0.3, 0.0], [0.0, 0.0]], sets=NO_GOAL)
    np.testing.assert_allclose(v, [VMAX, 0.0], atol=1e-15)


def test_vicsek_noise_is_uniform_on_eta():
    # Delta theta = eta (Phi(xi) - 1/2): 0 at xi = 0, within +-eta/2, uniform in Phi(xi)
    eta = PR.vicsek.eta
    for xi in (-3.0, -0.4, 0.0, 1.0, 8.0):
        v = school("vicsek", [[0.0, 0.0]], [[1.0, 0.0]], xi=xi, sets=NO_GOAL)
        dth = math.atan2(v[1], v[0])
        assert dth == pytest.approx(eta * (normal.cdf(xi) - 0.5), abs=1e-14)
        assert abs(dth) <= eta / 2
    xi = np.random.default_rng(0).standard_normal(4000)
    d = [math.atan2(*school("vicsek", [[0.0, 0.0]], [[1.0, 0.0]], xi=z, sets=NO_GOAL)[::-1])
         for z in xi[:400]]
    hist = np.histogram(d, bins=4, range=(-eta / 2, eta / 2))[0]
    assert hist.min() > 70      # 100 each expected


def test_vicsek_flies_at_constant_speed_with_the_goal_added():
    v = school("vicsek", [[0.0, 0.0]], [[0.2, 0.0]], food=(0.0, 5.0))
    assert np.linalg.norm(v) == pytest.approx(VMAX, abs=1e-15)
    assert angle(v) == pytest.approx(45.0, abs=1e-12)


# ---------------------------------------------------------------- boids [V rules, I form]

F = PR.boids.a_max * DT                            # the steering limit of one step


def test_boids_separation_dominates_at_close_range():
    # both at rest, the neighbour 0.3 m east (within r_sep): separation west (1.5 f)
    # beats cohesion east (1.0 f); alignment toward a mean velocity 0 brakes nothing
    v = school("boids", [[0.0, 0.0], [0.3, 0.0]], [[0.0, 0.0], [0.0, 0.0]], sets=NO_GOAL)
    np.testing.assert_allclose(v, [-(PR.boids.w_sep - PR.boids.w_coh) * F, 0.0],
                               atol=1e-15)
    # beyond r_sep, within r_nbr: cohesion only, toward it
    v = school("boids", [[0.0, 0.0], [1.5, 0.0]], [[0.0, 0.0], [0.0, 0.0]], sets=NO_GOAL)
    np.testing.assert_allclose(v, [PR.boids.w_coh * F, 0.0], atol=1e-15)
    # beyond r_nbr: nothing
    v = school("boids", [[0.0, 0.0], [2.5, 0.0]], [[0.0, 0.0], [0.0, 0.0]], sets=NO_GOAL)
    np.testing.assert_allclose(v, [0.0, 0.0], atol=1e-15)


def test_boids_separation_weighs_by_inverse_distance():
    # neighbours 0.2 m east and 0.8 m north: target mean u(x_i - x_j) / d
    x = [[0.0, 0.0], [0.2, 0.0], [0.0, 0.8]]
    vel = [[0.0, 0.0]] * 3
    v = school("boids", x, vel, sets=NO_GOAL + ["prey.boids.w_coh=0", "prey.boids.w_ali=0"])
    t = np.array([-1 / 0.2, -1 / 0.8]) / 2
    np.testing.assert_allclose(v, PR.boids.w_sep * F * u(t), atol=1e-15)


def test_boids_align_by_a_limited_steering_force():
    # moving +x at v_max, a neighbour 1.5 m off moving +y: f = truncate(v_max (0,1) - v, f)
    x = [[0.0, 0.0], [0.0, 1.5]]
    vel = [[VMAX, 0.0], [0.0, VMAX]]
    v = school("boids", x, vel, sets=NO_GOAL + ["prey.boids.w_coh=0"])
    np.testing.assert_allclose(v, [VMAX, 0.0] + F * u([-1.0, 1.0]), atol=1e-15)


def test_boids_seek_the_food_and_stay_within_v_max():
    v = school("boids", [[0.0, 0.0]], [[VMAX, 0.0]], food=(-5.0, 0.0))
    np.testing.assert_allclose(v, [VMAX - PR.lambda_ * F, 0.0], atol=1e-15)
    rng = np.random.default_rng(1)
    for _ in range(30):
        x = rng.uniform(-1.5, 1.5, (5, 2))
        vel = rng.normal(0, 1, (5, 2))
        assert np.linalg.norm(school("boids", x, vel, food=(3.0, 3.0))) <= VMAX + 1e-15


# ------------------------------------------------------ Domenici 2011 [V secondary, R]

ESC = 90.0 + math.degrees(math.asin(PR.v_max / PD.v_max))       # 140.3 deg


def test_domenici_escapes_at_the_optimal_angle_from_the_predators_bearing():
    # the predator at (2, 0.5) flies west along y = 0.5; the prey below its track
    xp, vp = np.array([2.0, 0.5]), np.array([-PD.v_max, 0.0])
    d = np.array(sc.domenici(0.0, 0.0, *xp, *vp, PR.v_max / PD.v_max))
    assert np.linalg.norm(d) == pytest.approx(1.0, abs=1e-15)
    assert math.degrees(math.acos(d @ u(xp))) == pytest.approx(ESC, abs=1e-10)
    assert d[1] < 0                                  # away from the track's side
    # mirrored: a prey above the track escapes upward
    d = np.array(sc.domenici(0.0, 1.0, *xp, *vp, PR.v_max / PD.v_max))
    assert math.degrees(math.acos(d @ u(xp - [0.0, 1.0]))) == pytest.approx(ESC, abs=1e-10)
    assert d[1] > 0


def test_domenici_faster_prey_run_straight_away():
    d = sc.domenici(0.0, 0.0, 1.0, 0.0, -1.0, 0.3, 1.5)
    np.testing.assert_allclose(d, [-1.0, 0.0], atol=1e-15)


def test_domenici_velocity_from_the_nearest_threat_with_the_schools_push():
    th = [[6.0, 6.0], [2.0, 0.5]]
    pv = [[0.0, 0.0], [-PD.v_max, 0.0]]
    push = (0.1, -0.05)
    v = school("domenici", [[0.0, 0.0]], [[0.0, 0.0]], threats=th, pred_vel=pv, push=push)
    d = np.array(sc.domenici(0.0, 0.0, 2.0, 0.5, -PD.v_max, 0.0, PR.v_max / PD.v_max))
    want = PR.lambda_e * d + push
    np.testing.assert_allclose(v, want * min(1.0, VMAX / np.linalg.norm(want)), atol=1e-15)
    # a given speed ratio replaces the teams' speed limits
    v = school("domenici", [[0.0, 0.0]], [[0.0, 0.0]], threats=th, pred_vel=pv,
               sets=["prey.domenici.speed_ratio=0.5"])
    assert math.degrees(math.acos(u(v) @ u([2.0, 0.5]))) == pytest.approx(120.0, abs=1e-10)


def test_domenici_forages_as_the_paper_without_a_threat():
    v = school("domenici", [[0.0, 0.0]], [[0.0, 0.0]], food=(3.0, 1.0), vg=(0.2, 0.1),
               push=(0.05, 0.0))
    np.testing.assert_allclose(v, prm.forage(0.0, 0.0, 3.0, 1.0, 0.2, 0.1, 0.05, 0.0,
                                             PR.lambda_, PR.beta, VMAX), atol=0)
