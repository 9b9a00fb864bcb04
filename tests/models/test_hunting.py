"""The pod's plug-in pursuit rules (models/hunting.py, docs/strategies.md), each on
hand-built cases taken from its source."""

import math

import numpy as np
import pytest

from baitball.config import Predators, Prey, load_config
from baitball.engine.params import option, record
from baitball.models import hunting as hu

PD, PR = Predators(), Prey()
VMAX = PD.v_max                                   # 1.3
INF = math.inf


def u(v):
    v = np.asarray(v, float)
    return v / np.linalg.norm(v)


def rec(strategy, *sets):
    return record(load_config("paper", overrides=[f"predators.strategy={strategy}", *sets]))


def pod_row(xp, q, cut=()):
    """Row ``q`` of the pod's graph: distances, inf for the links in ``cut``."""
    xp = np.asarray(xp, float)
    d = np.sqrt(((xp - xp[q]) ** 2).sum(-1))
    for j in cut:
        d[j] = INF
    return d


def hunt(strategy, xp, prey, prey_vel=None, q=0, seen=None, xg=(0.0, 0.0), cut=(), sets=()):
    """``hunting.velocity`` of predator ``q`` seeing ``prey`` (all of them, or ``seen``)."""
    xp, prey = np.asarray(xp, float), np.asarray(prey, float)
    vel = np.zeros_like(prey) if prey_vel is None else np.asarray(prey_vel, float)
    vn = np.arange(prey.shape[0], dtype=np.int64) if seen is None \
        else np.asarray(seen, dtype=np.int64)
    return np.array(hu.velocity(rec(strategy, *sets), q, xp, pod_row(xp, q, cut), vn, 0,
                                vn.shape[0], prey, vel, xg[0], xg[1]))


def test_codes_follow_the_schema():
    for name, code in (("paper", hu.PAPER), ("pure-pursuit", hu.PURE_PURSUIT),
                       ("predictive-pursuit", hu.PREDICTIVE_PURSUIT),
                       ("wolf-pack", hu.WOLF_PACK), ("janosov", hu.JANOSOV)):
        assert option("predators.strategy", name) == code


def test_nearest_by_track_ties_to_the_lower_index():
    xm = np.array([[5.0, 0.0], [0.0, 3.0], [-3.0, 0.0], [9.0, 9.0]])
    vn = np.array([0, 1, 2, 3], dtype=np.int64)
    assert hu.nearest(0.0, 0.0, vn, 0, 4, xm) == 1          # 3 m, tie with 2: the lower
    assert hu.nearest(0.0, 0.0, vn, 2, 4, xm) == 2          # a slice of the list
    assert hu.nearest(0.0, 0.0, vn, 2, 2, xm) == -1         # sees none


# ---------------------------------------------------------------- pure pursuit [V]


def test_pure_pursuit_heads_straight_at_the_nearest_prey_at_full_speed():
    # prey at 5 m (3, 4) and 7 m: v = v_max u(e - p) toward the nearer
    v = hunt("pure-pursuit", [[0.0, 0.0], [8.0, 8.0]], [[3.0, 4.0], [-7.0, 0.0]],
             prey_vel=[[1.0, 0.0], [0.0, 1.0]])
    np.testing.assert_allclose(v, VMAX * np.array([0.6, 0.8]), atol=1e-15)


def test_pure_pursuit_without_prey_in_sight_heads_for_x_g():
    # sensing nothing itself (seen = []), it heads for its x^g
    v = hunt("pure-pursuit", [[1.0, 1.0]], [[3.0, 4.0]], seen=[], xg=(1.0, -4.0))
    np.testing.assert_allclose(v, [0.0, -VMAX], atol=1e-15)


# ------------------------------------------------------ predictive pursuit [V] (Reynolds)


def test_predictive_pursuit_aims_at_the_predicted_point():
    # e = (4, 0) moving (0, 1): T = |e - p| / v_max, aim e + v_e T
    e, ve = np.array([4.0, 0.0]), np.array([0.0, 1.0])
    T = 4.0 / VMAX
    v = hunt("predictive-pursuit", [[0.0, 0.0]], [e], prey_vel=[ve])
    np.testing.assert_allclose(v, VMAX * u(e + ve * T), atol=1e-14)
    np.testing.assert_allclose(hu.predicted(4.0, 0.0, 0.0, 1.0, 0.0, 0.0, VMAX),
                               e + ve * T, atol=1e-15)


def test_predictive_pursuit_of_a_target_at_rest_is_pure_pursuit():
    v = hunt("predictive-pursuit", [[0.0, 0.0]], [[-3.0, 4.0]])
    np.testing.assert_allclose(v, hunt("pure-pursuit", [[0.0, 0.0]], [[-3.0, 4.0]]),
                               atol=1e-15)


def test_predictive_pursuit_of_a_crossing_target_leads_by_a_fixed_angle():
    # a target crossing at right angles at speed s: e + v_e d / v_max, the aim at
    # atan(s / v_max) off the line of sight whatever the distance d
    for d in (1.0, 4.0, 16.0):
        v = hunt("predictive-pursuit", [[0.0, 0.0]], [[d, 0.0]], prey_vel=[[0.0, 0.7]])
        assert math.atan2(v[1], v[0]) == pytest.approx(math.atan2(0.7, VMAX), abs=1e-14)


# ------------------------------------------------------------- wolf pack (Muro 2011)


R_S, BAND = 1.0, 0.5   # the defaults


def test_wolf_defaults():
    assert (PD.wolf_pack.r_s, PD.wolf_pack.band) == (R_S, BAND) == (PD.r3, 0.5)


def test_wolf_approaches_until_the_safe_distance():
    # rule 1: beyond r_s, straight at the prey, whatever the other wolves
    xp = [[3.0, 0.0], [0.5, 0.0], [0.0, 0.8]]
    v = hunt("wolf-pack", xp, [[0.0, 0.0]])
    np.testing.assert_allclose(v, [-VMAX, 0.0], atol=1e-15)


def test_wolf_at_the_safe_distance_moves_away_from_the_wolves_in_position():
    # rule 2: wolf 0 at 0.9 m of the prey; wolves 1 and 2 in position (within r_s +
    # band), wolf 3 far off (not in position): away from 1 and 2 only
    prey = [[0.0, 0.0]]
    xp = np.array([[0.9, 0.0], [0.0, 1.2], [0.0, -1.0], [5.0, 5.0]])
    v = hunt("wolf-pack", xp, prey)
    d = -(u(xp[1] - xp[0]) + u(xp[2] - xp[0]))
    np.testing.assert_allclose(v, VMAX * u(d), atol=1e-14)
    assert v[0] > 0    # pushed out along the ring, away from both


def test_wolf_in_position_alone_holds():
    # no other wolf in position: it stays at its safe distance
    v = hunt("wolf-pack", [[0.0, 0.7], [4.0, 0.0]], [[0.0, 0.0]])
    np.testing.assert_allclose(v, [0.0, 0.0], atol=1e-15)


def test_wolf_ignores_a_teammate_whose_link_is_cut_or_beyond_the_band():
    xp = [[0.9, 0.0], [-0.9, 0.1], [0.0, R_S + BAND + 0.01]]
    v = hunt("wolf-pack", xp, [[0.0, 0.0]], cut=(1,))
    np.testing.assert_allclose(v, [0.0, 0.0], atol=1e-15)
    v = hunt("wolf-pack", xp, [[0.0, 0.0]])
    np.testing.assert_allclose(v, VMAX * u(-(np.array(xp[1]) - xp[0])), atol=1e-14)


@pytest.mark.slow
def test_wolves_spread_round_the_prey():
    # four wolves bunched on one side of a prey at rest spread round it
    prey = np.array([[0.0, 0.0]])
    a = np.radians([-20.0, -5.0, 10.0, 25.0])
    xp = np.stack([0.95 * np.cos(a), 0.95 * np.sin(a)], -1)
    dt = 0.05

    def gap(xp):
        ang = np.sort(np.arctan2(xp[:, 1], xp[:, 0]))
        return max(np.diff(np.r_[ang, ang[0] + 2 * np.pi]))

    before = gap(xp)
    for _ in range(300):
        xp = xp + dt * np.array([hunt("wolf-pack", xp, prey, q=q) for q in range(4)])
    assert gap(xp) < 0.6 * before
    d = np.linalg.norm(xp, axis=1)
    assert (d <= R_S + BAND + VMAX * dt).all()    # they circle, not leave


# ------------------------------------------------------------ Janosov et al. 2017 [I]


def test_janosov_defaults_keep_the_source_ratio():
    # the source's R = 0.2, C = 0.5 (C / R^2 = 12.5), with R the pod's separation radius
    j = PD.janosov
    assert (j.tau, j.r_rep) == (1.0, PD.r_sep)
    assert j.c_rep / j.r_rep ** 2 == pytest.approx(0.5 / 0.2 ** 2)


def test_janosov_chaser_aims_at_the_predicted_point():
    # r_p = r_e + v_max^e u(v_e) tau: the escaper's speed limit, not its speed
    e, ve = np.array([4.0, 0.0]), np.array([0.0, 0.3])
    v = hunt("janosov", [[0.0, 0.0]], [e], prey_vel=[ve])
    rp = e + PR.v_max * u(ve) * PD.janosov.tau
    np.testing.assert_allclose(v, VMAX * u(rp), atol=1e-14)
    v = hunt("janosov", [[0.0, 0.0]], [e], prey_vel=[ve], sets=["predators.janosov.tau=0"])
    np.testing.assert_allclose(v, [VMAX, 0.0], atol=1e-15)


def test_janosov_chaser_is_repelled_by_a_close_teammate():
    # a teammate 0.5 m behind-left (within R): C v_max (r_i - r_j) / d^3 added, clipped
    e = np.array([10.0, 0.0])
    xp = np.array([[0.0, 0.0], [-0.3, 0.4]])
    v = hunt("janosov", xp, [e])
    c = PD.janosov.c_rep
    want = VMAX * u(e) + c * VMAX * (xp[0] - xp[1]) / 0.5 ** 3
    np.testing.assert_allclose(v, VMAX * u(want), atol=1e-14)   # |want| > v_max
    assert v[1] < 0 and v[0] > 0
    # a weak repulsion from a teammate ahead is added (slowing), not normalised
    xp = np.array([[0.0, 0.0], [0.3, 0.4]])
    v = hunt("janosov", xp, [e], sets=["predators.janosov.c_rep=0.01"])
    want = VMAX * u(e) + 0.01 * VMAX * (xp[0] - xp[1]) / 0.5 ** 3
    assert np.linalg.norm(want) < VMAX
    np.testing.assert_allclose(v, want, atol=1e-14)


def test_janosov_teammate_beyond_r_or_cut_is_ignored():
    e = np.array([10.0, 0.0])
    for xp, cut in (([[0.0, 0.0], [0.0, PD.janosov.r_rep + 0.01]], ()),
                    ([[0.0, 0.0], [0.0, 0.3]], (1,))):
        v = hunt("janosov", xp, [e], cut=cut)
        np.testing.assert_allclose(v, [VMAX, 0.0], atol=1e-15)


@pytest.mark.parametrize("strategy", ["pure-pursuit", "predictive-pursuit", "wolf-pack",
                                      "janosov"])
def test_every_rule_is_within_the_speed_limit(strategy):
    rng = np.random.default_rng(3)
    for _ in range(50):
        xp = rng.uniform(-3, 3, (5, 2))
        prey = rng.uniform(-3, 3, (4, 2))
        v = hunt(strategy, xp, prey, prey_vel=rng.normal(0, 1, (4, 2)), q=2)
        assert np.isfinite(v).all() and np.linalg.norm(v) <= VMAX * (1 + 1e-12)
