"""Prey behaviour (MODEL.md §4): spacing, separation, foraging, evasion, alarm."""

import numpy as np
import pytest

from baitball.config import Prey
from baitball.geometry import norm
from baitball.models import prey as prm

P = Prey()


def _terms(x, r=P.r, r_c=P.r_c):
    x = np.asarray(x, float)[None]
    member = np.ones(x.shape[:2], bool)
    adj, diff, dist = prm.neighbourhood(x, member, r_c)
    return prm.spacing(diff, dist, adj, r)[0], prm.separation(diff, dist, member, r)[0]


@pytest.mark.parametrize("d", [0.3, 0.7, 1.4, 2.5])
def test_pair_spacing_is_a_spring_of_rest_length_r(d):
    delta, sep = _terms([[0.0, 0.0], [d, 0.0]])
    # closed form for two nodes: delta_0 = (d - r) e_x, s_0 = -(r - d)^+ e_x
    np.testing.assert_allclose(delta[0], [d - P.r, 0.0], atol=1e-15)
    np.testing.assert_allclose(sep[0], [-max(P.r - d, 0.0), 0.0], atol=1e-15)
    np.testing.assert_allclose(delta[1], -delta[0])


def test_spacing_equilibrium_is_at_distance_r():
    # integrate x' = gamma (delta + s) for a pair and for a triangle from far apart / close
    for x0 in ([[0.0, 0.0], [0.2, 0.0]], [[0.0, 0.0], [2.6, 0.3]],
               [[0.0, 0.0], [0.3, 0.0], [0.1, 0.4]]):
        x = np.array(x0, float)
        for _ in range(4000):
            delta, sep = _terms(x)
            x = x + 0.01 * P.gamma * (delta + sep)
        d = norm(x[:, None] - x[None])[np.triu_indices(len(x), 1)]
        np.testing.assert_allclose(d, P.r, atol=1e-6)


def test_alone_no_spacing_and_out_of_range_ignored():
    delta, sep = _terms([[0.0, 0.0], [P.r_c + 0.5, 0.0]])
    assert np.all(delta == 0) and np.all(sep == 0)


def test_separation_is_summed_not_averaged():
    # four close neighbours on one side push twice as hard as two
    two = _terms([[0, 0], [0.5, 0.01], [0.5, -0.01]])[1][0]
    four = _terms([[0, 0], [0.5, 0.01], [0.5, -0.01], [0.5, 0.02], [0.5, -0.02]])[1][0]
    assert four[0] < 1.9 * two[0] < 0


def test_coincident_agents_do_not_nan():
    delta, sep = _terms(np.zeros((3, 2)))
    assert np.isfinite(delta).all() and np.isfinite(sep).all()


def test_forage_saturates_and_clips():
    x = np.zeros((1, 1, 2))
    w = np.array([[[10.0, 0.0]]])
    v = prm.forage(x, w, np.zeros_like(x), np.zeros_like(x), P)
    np.testing.assert_allclose(v[0, 0], [min(P.lambda_, P.v_max), 0.0])
    w = np.array([[[0.3, 0.0]]])          # inside the unit ball h is linear
    v = prm.forage(x, w, np.zeros_like(x), np.zeros_like(x), P)
    np.testing.assert_allclose(v[0, 0], [P.lambda_ * 0.3, 0.0])


def test_evasion_flees_and_dodges_to_its_own_side():
    # predator at the origin moving +x; prey ahead-left at (1, 0.2) flees and dodges left (+y)
    x = np.array([[[1.0, 0.2]]])
    threat = np.zeros((1, 1, 1, 2))
    v = prm.evade(x, threat, np.ones((1, 1, 1), bool), np.array([[[1.0, 0.0]]]),
                  np.zeros_like(x), P)[0, 0]
    e = np.array([1.0, 0.2]) / np.hypot(1.0, 0.2)
    assert v @ e > 0 and v[1] > e[1] * np.linalg.norm(v)
    assert np.linalg.norm(v) <= P.v_max + 1e-12
    # mirrored prey dodges the other way
    v2 = prm.evade(x * [1, -1], threat, np.ones((1, 1, 1), bool), np.array([[[1.0, 0.0]]]),
                   np.zeros_like(x), P)[0, 0]
    np.testing.assert_allclose(v2, v * [1, -1])


def test_evasion_sums_threats_weighted_by_closeness():
    # two predators, the near one at distance 1 (east), the far one at 3 (north)
    x = np.zeros((1, 1, 2))
    threat = np.array([[[[1.0, 0.0], [0.0, 3.0]]]])
    on = np.ones((1, 1, 2), bool)
    p = P.model_copy(update={"eta": 0.0})
    v = prm.evade(x, threat, on, np.zeros((1, 2, 2)), np.zeros_like(x), p)[0, 0]
    e = np.array([-1.0, 0.0]) / 1.0 + np.array([0.0, -1.0]) / 3.0
    np.testing.assert_allclose(v, P.lambda_e * e / np.linalg.norm(e))


def test_one_hop_alarm_uses_the_nearest_detecting_neighbour():
    x = np.array([[[0.0, 0.0], [1.0, 0.0], [2.0, 0.0], [9.0, 0.0]]])
    member = np.ones((1, 4), bool)
    adj, _, dist = prm.neighbourhood(x, member, 1.5)
    detect = np.array([[[False], [False], [True], [False]]])   # only prey 2 sees it
    src = prm.alarm_sources(adj, dist, detect)[0, :, 0]
    assert src.tolist() == [-1, 2, 2, -1]   # 1 hears 2; 0 is two hops away; 3 is alone


def test_hover_target_is_in_the_band_outside_the_arena():
    x = np.array([[[10.2, 3.0], [-11.0, -12.0], [0.0, 10.01]]])
    t = prm.hover_target(x, 10.0, 0.5)[0]
    np.testing.assert_allclose(t, [[10.5, 3.0], [-10.5, -10.5], [0.0, 10.5]])
