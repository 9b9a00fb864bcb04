"""The predator state machine (MODEL.md §5.5) and Table I velocities, on constructed cases."""

import numpy as np
import pytest

from baitball.config import Predators
from baitball.geometry import norm
from baitball.models import predators as pm

P = Predators()
INF = np.inf


def ring(n=6, r=P.r2, center=(0.0, 0.0)):
    a = 2 * np.pi * np.arange(n) / n
    return np.stack([center[0] + r * np.cos(a), center[1] + r * np.sin(a)], -1)[None]


def call(mode, t=10.0, t_entered=0.0, xp=None, xg=None, prey_g=None, prey_d=None,
         trap=None, target_gone=None, rr=0, visible_any=True, attacker_done=False, c2=None):
    mode = np.asarray(mode, dtype=np.int8)[None]
    Pn = mode.shape[1]
    xp = ring(Pn) if xp is None else np.asarray(xp, float)[None]
    xg = np.zeros((1, Pn, 2)) if xg is None else np.broadcast_to(np.asarray(xg, float), (1, Pn, 2))
    prey_g = np.zeros((1, Pn, 1)) if prey_g is None else np.asarray(prey_g, float)[None]
    prey_d = np.full_like(prey_g, 2.0) if prey_d is None else np.asarray(prey_d, float)[None]
    dist_g = norm(xg - xp)
    trap = np.full((1, Pn), -1) if trap is None else np.asarray(trap)[None]
    gone = np.zeros((1, Pn), bool) if target_gone is None else np.asarray(target_gone)[None]
    c2 = np.ones((1, Pn)) if c2 is None else np.asarray(c2, float)[None]
    te = np.broadcast_to(np.asarray(t_entered, float), (1, Pn))
    return pm.transition(mode, te, np.array([t]), P, dist_g, prey_g, prey_d, trap, gone, c2,
                         np.ones((1, Pn)), np.array([rr]), np.array([visible_any]),
                         np.array([attacker_done]), xp, xg)


def test_chase_to_encircle_at_r1_after_dwell():
    xp = [[P.r1 - 0.1, 0.0], [P.r1 + 0.1, 0.0]]
    tr = call([pm.S0, pm.S0], xp=xp)
    assert tr.mode[0].tolist() == [pm.S1, pm.S0]
    # not before the dwell time has passed
    tr = call([pm.S0, pm.S0], xp=xp, t=10.0, t_entered=10.0 - 0.5 * P.t_dwell)
    assert tr.mode[0].tolist() == [pm.S0, pm.S0]


def test_lost_school_sends_back_to_chase():
    xp = [[P.r_lost + 0.5, 0.0], [P.r2, 0.0]]
    tr = call([pm.S1, pm.S1], xp=xp)
    assert tr.mode[0, 0] == pm.S0 and tr.mode[0, 1] == pm.S1


def test_outlier_goes_to_nearest_free_predator():
    # two prey: #0 in the school, #1 an outlier beyond r_g; predator 2 is nearest to it
    Pn = 6
    prey_g = np.tile([0.5, P.r_g + 1.0], (Pn, 1))
    prey_d = np.tile([2.5, 1.4 * P.r2], (Pn, 1))
    prey_d[2, 1] = 1.0
    prey_d[4, 1] = 1.6 * P.r2        # too far to trap
    tr = call([pm.S1] * Pn, prey_g=prey_g, prey_d=prey_d)
    assert tr.mode[0].tolist() == [1, 1, 2, 1, 1, 1]
    assert tr.trap[0, 2] == 1 and (tr.trap[0, [0, 1, 3, 4, 5]] == -1).all()
    # an outlier already trapped is not taken twice
    mode = [pm.S1] * Pn
    mode[2] = pm.S2
    trap = [-1] * Pn
    trap[2] = 1
    tr = call(mode, prey_g=prey_g, prey_d=prey_d, trap=trap)
    assert (tr.mode[0] == pm.S2).sum() == 1


def test_trap_ends_when_outlier_back_or_gone():
    prey_g = np.array([[P.r_g - 0.5], [P.r_g + 1.0]])
    tr = call([pm.S2, pm.S2], prey_g=prey_g, trap=[0, 0], xp=ring(2)[0])
    assert tr.mode[0].tolist() == [pm.S1, pm.S2]
    tr = call([pm.S2, pm.S2], prey_g=np.full((2, 1), P.r_g + 1.0), trap=[0, 0],
              target_gone=[True, False], xp=ring(2)[0])
    assert tr.mode[0].tolist() == [pm.S1, pm.S2]
    assert tr.trap[0].tolist() == [-1, 0]


def test_attack_by_turns_on_a_closed_ring():
    tr = call([pm.S1] * 6, rr=7)
    assert tr.mode[0].tolist() == [1, 3, 1, 1, 1, 1]   # 7 % 6 = predator 1
    assert tr.new_attack[0].sum() == 1 and tr.rr[0] == 8
    # no attack while someone traps, or with the ring open
    tr = call([pm.S1, pm.S2, pm.S1, pm.S1, pm.S1, pm.S1], prey_g=np.full((6, 1), P.r_g + 1),
              trap=[-1, 0, -1, -1, -1, -1])
    assert (tr.mode[0] != pm.S3).all()
    xp = ring(6)[0].copy()
    xp[3] *= (P.r2 + 1.5 * P.ring_tol) / P.r2
    tr = call([pm.S1] * 6, xp=xp)
    assert (tr.mode[0] != pm.S3).all() and tr.rr[0] == 0


def test_end_of_attack_regroups_everyone_at_once():
    # S3 -> S0 for all, overriding the dwell time; the new S0 does not jump on to S1
    tr = call([pm.S3, pm.S1, pm.S2, pm.S1], xp=ring(4)[0], t=10.0, t_entered=9.9,
              attacker_done=True, trap=[-1, -1, 0, -1])
    assert tr.mode[0].tolist() == [pm.S0] * 4


def test_no_prey_visible_means_return():
    tr = call([pm.S0, pm.S1, pm.S3], xp=ring(3)[0], visible_any=False)
    assert (tr.mode[0] == pm.RETURN).all()


def test_c2_turns_towards_the_emptier_side():
    # predator 0 faces x^g = origin from (0, -3); the others are on its left (x < 0)
    xp = np.array([[[0.0, -3.0], [-2.0, -2.0], [-2.5, 0.5]]])
    xg = np.zeros((1, 3, 2))
    c2 = pm.encircle_direction(xp, xg, np.full((1, 3), -7.0))
    assert c2[0, 0] == 1.0   # counter-clockwise from (0, -3) heads to +x, the empty side
    # counter-clockwise velocity of Table I at (0, -3) points to +x indeed
    on_orbit = np.array([[[0.0, -P.r2]]])
    v = pm.desired_direction(np.array([[pm.S1]]), on_orbit, xg[:, :1], xg[:, :1],
                             np.zeros((1, 1, 2)), np.array([[1.0]]), on_orbit, P, 0.1)
    np.testing.assert_allclose(v[0, 0], [1.0, 0.0], atol=1e-12)
    # tie: the drawn value is used
    c2 = pm.encircle_direction(np.array([[[0.0, -3.0]]]), np.zeros((1, 1, 2)), np.full((1, 1), -1.0))
    assert c2[0, 0] == -1.0


def _dir(mode, xp, xg=(0.0, 0.0), w=(0.0, 0.0), vw=(0.0, 0.0), c2=1.0, home=(0.0, 0.0)):
    a = lambda v: np.asarray(v, float)[None, None]  # noqa: E731
    return pm.desired_direction(np.array([[mode]]), a(xp), a(xg), a(w), a(vw),
                                np.array([[c2]]), a(home), P, 0.1)[0, 0]


def test_table1_directions():
    np.testing.assert_allclose(_dir(pm.S0, (3.0, 4.0)), [-0.6, -0.8])
    # S1 on the orbit: purely tangential, counter-clockwise for c2 = +1
    np.testing.assert_allclose(_dir(pm.S1, (P.r2, 0.0)), [0.0, 1.0], atol=1e-12)
    # S1 outside the orbit: the radial term pulls inward
    assert _dir(pm.S1, (P.r2 + 1.0, 0.0))[0] < 0
    # S3: intercept the predicted target w + dt v_w
    np.testing.assert_allclose(_dir(pm.S3, (0.0, 0.0), w=(1.0, 0.0), vw=(0.0, 10.0)),
                               np.array([1.0, 1.0]) / np.sqrt(2))
    # RETURN: saturated, so it slows down near home
    np.testing.assert_allclose(_dir(pm.RETURN, (0.2, 0.0)), [-0.2, 0.0])


@pytest.mark.parametrize("angle", [0.3, 1.5, 2.8, -0.7, -2.5])
def test_trap_circles_the_short_way_to_the_far_side(angle):
    # outlier w at (3, 0), school at the origin: the far side is the +x side of w
    w = np.array([3.0, 0.0])
    r = 1.2 * P.r3
    xp = w + r * np.array([np.cos(np.pi - angle), np.sin(np.pi - angle)])
    v = _dir(pm.S2, xp, xg=(0.0, 0.0), w=w)
    rel = xp - w
    ang_rate = (rel[0] * v[1] - rel[1] * v[0])
    # the angle of rel (from the school side, pi) must move toward 0 (the far side):
    # for rel above the x axis that is clockwise (negative rate), below counter-clockwise
    assert np.sign(ang_rate) == -np.sign(rel[1])


def test_velocity_eq1_is_clipped():
    v = pm.velocity(np.array([[[1.0, 0.0]]]), np.array([[[1.0, 0.0]]]), np.zeros((1, 1, 2)),
                    np.array([[False]]), P)
    np.testing.assert_allclose(v[0, 0], [P.v_max, 0.0])
