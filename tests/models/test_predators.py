"""The predator state machine (MODEL.md §5.5, paper Table I) and the velocities of each
state, one rule at a time on constructed cases."""

import itertools
import math

import numpy as np
import pytest

from baitball.config import Predators
from baitball.engine.params import option
from baitball.models import predators as pm
from baitball.models.planar import tie_direction
from baitball.models.spacing import school_radius, spacing_separation

from neighbour_lists import csr

P = Predators()
INF = math.inf
S0, S1, S2, S3, RETURN = pm.S0, pm.S1, pm.S2, pm.S3, pm.RETURN


def u(v):
    v = np.asarray(v, float)
    return v / np.linalg.norm(v)


def lists(prey_g, prey_d):
    """What each predator sees, from dense (P, N) distances (inf: unseen): ``vptr, vn,
    vg, vd``."""
    prey_g, prey_d = np.asarray(prey_g, float), np.asarray(prey_d, float)
    vptr, vn, vg, vd = [0], [], [], []
    for p in range(prey_g.shape[0]):
        for n in range(prey_g.shape[1]):
            if np.isfinite(prey_g[p, n]):
                vn.append(n)
                vg.append(prey_g[p, n])
                vd.append(prey_d[p, n])
        vptr.append(len(vn))
    return (np.array(vptr, dtype=np.int64), np.array(vn or [0], dtype=np.int64),
            np.array(vg or [0.0], dtype=np.float64), np.array(vd or [0.0], dtype=np.float64))


#: A hand-built school's radius R: a trapped outlier is back within it, and an outlier
#: beyond R + r_g
R = 2.0


def transition(old, dwelt=True, trap_gone=False, trapped_g=INF, attack_done=False,
               dist_g=P.r2, after=pm.AFTER_NEAR):
    return pm.transition(old, dwelt, trap_gone, trapped_g, attack_done, dist_g, R, P.r1,
                         P.r_lost, after)


# ------------------------------------------------------------------ schema codes


def test_codes_follow_the_schema():
    assert option("predators.c3_rule", "away") == pm.C3_AWAY
    assert option("predators.c3_rule", "printed") == pm.C3_PRINTED
    assert option("predators.after_attack", "chase") == pm.AFTER_CHASE
    assert option("predators.after_attack", "encircle-near") == pm.AFTER_NEAR
    assert pm.STATE_NAMES[S0] == "S0" and pm.STATE_NAMES[RETURN] == "RETURN"
    assert len({S0, S1, S2, S3, RETURN}) == 5


# ------------------------------------------------------------------- attack_over


def test_attack_over_kill_target_gone_or_timeout():
    t_att = P.t_attack
    assert pm.attack_over(S3, 1, False, 10.0, 9.0, t_att)
    assert pm.attack_over(S3, 0, True, 10.0, 9.0, t_att)
    assert not pm.attack_over(S3, 0, False, 10.0, 9.0, t_att)
    assert pm.attack_over(S3, 0, False, 10.0 + t_att, 10.0, t_att)
    assert pm.attack_over(S3, 0, False, 10.0 + t_att - 1e-12, 10.0, t_att)  # rounding
    assert not pm.attack_over(S3, 0, False, 10.0 + t_att - 0.01, 10.0, t_att)
    # only a running attack ends
    for mode in (S0, S1, S2, RETURN):
        assert not pm.attack_over(mode, 1, True, 100.0, 0.0, t_att)


# -------------------------------------------------------------------- transition


def test_s0_to_s1_within_r1_after_dwell():
    assert transition(S0, dist_g=P.r1 - 0.1) == (S1, False)
    assert transition(S0, dist_g=P.r1) == (S1, False)
    assert transition(S0, dist_g=P.r1 + 0.1) == (S0, True)
    # not before the dwell time has passed
    assert transition(S0, dwelt=False, dist_g=P.r1 - 0.1) == (S0, False)


@pytest.mark.parametrize("old", [S1, S3])
def test_end_of_attack_rechases_only_a_school_out_of_reach(old):
    # overriding the dwell time; beyond r1 the whole pod chases, and the new S0 does not
    # go on to S1 in the same step
    far = P.r1 + 0.5
    assert transition(old, dwelt=False, attack_done=True, dist_g=far) == (S0, False)
    assert transition(old, dwelt=True, attack_done=True, dist_g=far, trapped_g=0.0) == \
        (S0, False)
    # within r1 it encircles again (an encircling predator stays, dwell and all)
    assert transition(old, dwelt=False, attack_done=True, dist_g=P.r1) == (S1, False)
    assert transition(old, dwelt=True, attack_done=True, dist_g=1.0) == (S1, old == S1)


@pytest.mark.parametrize("old", [S1, S3])
def test_end_of_attack_the_whole_pod_chases_again_by_default(old):
    # the paper: "the predator group is again in state 0", near or far
    for dist_g, dwelt in ((1.0, False), (1.0, True), (P.r1 + 0.5, True)):
        assert transition(old, dwelt=dwelt, attack_done=True, dist_g=dist_g,
                          after=pm.AFTER_CHASE) == (S0, False)
    assert option("predators.after_attack", P.after_attack) == pm.AFTER_CHASE


@pytest.mark.parametrize("after", [pm.AFTER_CHASE, pm.AFTER_NEAR])
def test_end_of_attack_leaves_a_trapper_trapping(after):
    # it drives its outlier on while the pod chases or rings again
    for dist_g in (1.0, P.r1 + 0.5):
        assert transition(S2, dwelt=False, attack_done=True, dist_g=dist_g,
                          after=after) == (S2, False)
    assert transition(S2, dwelt=True, attack_done=True, trapped_g=R - 0.5,
                      after=after) == (S1, False)


def test_end_of_attack_leaves_a_chaser_chasing():
    assert transition(S0, dwelt=False, attack_done=True, dist_g=1.0) == (S0, False)


def test_end_of_attack_leaves_return_alone():
    assert transition(RETURN, attack_done=True, dist_g=1.0) == (RETURN, True)


def test_s2_to_s1_when_the_outlier_is_back():
    # back within the school's radius R, not merely within R + r_g (the hysteresis)
    assert transition(S2, trapped_g=R - 0.5) == (S1, False)
    assert transition(S2, trapped_g=R) == (S1, False)
    assert transition(S2, trapped_g=R + 0.5 * P.r_g) == (S2, True)
    assert transition(S2, trapped_g=INF) == (S2, True)            # out of sight
    assert transition(S2, dwelt=False, trapped_g=R - 0.5) == (S2, False)


def test_s2_to_s1_when_the_outlier_is_gone_even_before_dwell():
    assert transition(S2, dwelt=False, trap_gone=True, trapped_g=INF) == (S1, False)
    assert transition(S2, dwelt=True, trap_gone=True, trapped_g=R + P.r_g + 3) == (S1, False)


@pytest.mark.parametrize("old", [S1, S2, S3])
def test_lost_school_sends_back_to_chase(old):
    assert transition(old, dist_g=P.r_lost + 0.5, trapped_g=R + P.r_g + 1) == (S0, False)
    assert transition(old, dist_g=P.r_lost, trapped_g=R + P.r_g + 1) == (old, True)
    assert transition(old, dwelt=False, dist_g=P.r_lost + 0.5, trapped_g=R + P.r_g + 1) == \
        (old, False)


def test_lost_school_leaves_return_and_s0_alone():
    assert transition(RETURN, dist_g=P.r_lost + 5) == (RETURN, True)
    assert transition(S0, dist_g=P.r_lost + 5) == (S0, True)


def test_one_transition_per_step_trap_gone_and_school_lost():
    # S2 -> S1 fires; S1 -> S0 (lost) must wait for the next step
    assert transition(S2, trap_gone=True, dist_g=P.r_lost + 1) == (S1, False)
    assert transition(S1, dwelt=False, dist_g=P.r_lost + 1) == (S1, False)


@pytest.mark.parametrize("after", [pm.AFTER_CHASE, pm.AFTER_NEAR])
def test_at_most_one_transition_on_every_combination(after):
    """Exhaustive: ``new`` is ``old`` or the target of one rule whose guard holds at
    ``old`` (no chaining); a guard that holds makes a change; ``dwelt`` survives only
    without a change."""
    for old, dwelt, gone, tg, done, dg in itertools.product(
            [S0, S1, S2, S3, RETURN], [False, True], [False, True],
            [1.0, R + 0.5, INF], [False, True], [1.0, P.r1 + 0.5, P.r_lost + 1.0]):
        targets = set()
        if done and old in (S1, S3):
            targets.add(S1 if after == pm.AFTER_NEAR and dg <= P.r1 else S0)
        if old == S2 and (gone or (dwelt and tg <= R)):
            targets.add(S1)
        if old == S0 and dwelt and dg <= P.r1:
            targets.add(S1)
        if old in (S1, S2, S3) and dwelt and dg > P.r_lost:
            targets.add(S0)
        new, still = pm.transition(old, dwelt, gone, tg, done, dg, R, P.r1, P.r_lost, after)
        case = (old, dwelt, gone, tg, done, dg)
        if targets:
            assert new in targets, case
        else:
            assert new == old, case
        assert still == (dwelt and new == old), case


# -------------------------------------------------------------- trapped_distance


def test_trapped_distance_seen_and_unseen():
    vptr, vn, vg, _ = lists([[0.5, INF, 3.5], [INF, 2.0, INF]], np.ones((2, 3)))
    assert pm.trapped_distance(0, 2, vptr, vn, vg) == 3.5
    assert pm.trapped_distance(0, 0, vptr, vn, vg) == 0.5
    assert pm.trapped_distance(0, 1, vptr, vn, vg) == INF
    assert pm.trapped_distance(1, 1, vptr, vn, vg) == 2.0
    assert pm.trapped_distance(1, 2, vptr, vn, vg) == INF


# ------------------------------------------------------------------ select_trap


def select_trap(new, prey_g, prey_d, dwelt=None, trap=None, r_far=None):
    new = np.array(new, dtype=np.int8)
    Pn = new.shape[0]
    dwelt = np.ones(Pn, np.bool_) if dwelt is None else np.array(dwelt, dtype=np.bool_)
    trap = np.full(Pn, -1, dtype=np.int64) if trap is None else np.array(trap, np.int64)
    prey_g = np.asarray(prey_g, float)
    vptr, vn, vg, vd = lists(prey_g, prey_d)
    pm.select_trap(new, dwelt, trap, vptr, vn, vg, vd, prey_g.shape[1], np.full(Pn, R_OUT),
                   np.full(Pn, R_FAR if r_far is None else r_far), P.r2)
    return new.tolist(), trap.tolist()


#: The outlier distance of the hand-built school, R + r_g, and how far out one is trapped
R_OUT = R + P.r_g
R_FAR = R_OUT + P.r_g


def test_trap_reach_is_one_r_g_beyond_the_outlier_distance_within_r_lost():
    assert pm.trap_reach(R_OUT, P.r_g, P.r3, P.r_lost) == R_FAR
    assert pm.trap_reach(5.5, 1.0, 1.0, 6.0) == 5.0   # the trapper behind at r3 <= r_lost


# ------------------------------------------------------------------ the ring's radii


def test_school_extent_is_its_farthest_prey_within_the_outlier_distance_capped_at_R():
    # predator 0 sees prey at 1.0, 2.0 and an outlier at 4.0; predator 1 sees none
    vptr, _, vg, _ = lists([[1.0, 2.0, 4.0], [INF, INF, INF]], [[1.0] * 3, [1.0] * 3])
    assert pm.school_extent(0, vptr, vg, 3.0, 3.5) == 2.0    # the outlier left out
    assert pm.school_extent(0, vptr, vg, 3.0, 4.0) == 3.0    # within r_out, capped at R
    assert pm.school_extent(0, vptr, vg, 1.5, 3.5) == 1.5
    assert pm.school_extent(1, vptr, vg, 3.0, 3.5) == 0.0    # none in sight


def test_ring_radii_clear_the_school_and_keep_their_distances_beyond_the_tight_ring():
    r1, r2, r_lost, clear, hold = P.r1, P.r2, P.r_lost, 0.35, 10.0
    # the paper's school of 16 (R = 2.1 m) leaves the radii as configured, bit for bit
    assert pm.ring_radii(school_radius(16, 1.0), r1, r2, r_lost, clear, hold) \
        == (r1, r2, r_lost)
    assert pm.ring_radii(0.0, r1, r2, r_lost, clear, hold) == (r1, r2, r_lost)
    # a school reaching 4 m: the tight ring at 4 + clear, the others as far beyond it
    g1, g2, gl = pm.ring_radii(4.0, r1, r2, r_lost, clear, hold)
    assert g2 == pytest.approx(4.0 + clear)
    assert (g1 - g2, gl - g2) == pytest.approx((r1 - r2, r_lost - r2))
    # no wider than the pod holds, and never narrower than r2
    assert pm.ring_radii(4.0, r1, r2, r_lost, clear, 3.0)[1] == pytest.approx(3.0)
    assert pm.ring_radii(4.0, r1, r2, r_lost, clear, 1.0) == (r1, r2, r_lost)
    # unset (the record's -1): as configured, whatever the school
    assert pm.ring_radii(4.0, r1, r2, r_lost, -1.0, hold) == (r1, r2, r_lost)


@pytest.mark.parametrize("P_", [3, 6, 10])
def test_a_ring_held_by_P_closes_2_P_r_d_of_circumference(P_):
    r_d = 2.0
    assert 2 * math.pi * pm.ring_hold(P_, r_d) == pytest.approx(2 * P_ * r_d)


def outlier_case(Pn=6):
    # prey 0 in the school, prey 1 an outlier beyond R + r_g; predator 2 nearest to it,
    # predator 4 too far (beyond 1.5 r2)
    prey_g = np.tile([0.5, R_OUT + 1.0], (Pn, 1))
    prey_d = np.tile([2.5, 1.4 * P.r2], (Pn, 1))
    prey_d[2, 1] = 1.0
    prey_d[4, 1] = 1.6 * P.r2
    return prey_g, prey_d


def test_outlier_goes_to_its_nearest_free_predator():
    new, trap = select_trap([S1] * 6, *outlier_case())
    assert new == [S1, S1, S2, S1, S1, S1]
    assert trap == [-1, -1, 1, -1, -1, -1]


def test_the_farthest_outlier_goes_first_one_per_step():
    prey_g = np.tile([0.5, R_OUT + 0.3, R_OUT + 0.8], (3, 1))
    prey_d = np.tile([2.0, 1.0, 2.0], (3, 1))
    prey_d[1, 2] = 1.5
    new, trap = select_trap([S1] * 3, prey_g, prey_d)
    assert new == [S1, S2, S1] and trap == [-1, 2, -1]


def test_one_trap_at_a_time():
    prey_g, prey_d = outlier_case()
    new, trap = select_trap([S1, S1, S2, S1, S1, S1], prey_g, prey_d,
                            trap=[-1, -1, 1, -1, -1, -1])
    assert new == [S1, S1, S2, S1, S1, S1] and trap == [-1, -1, 1, -1, -1, -1]
    # a second outlier waits while one is trapped, and goes once the trap is over
    prey_g = np.hstack([prey_g, np.full((6, 1), R_OUT + 0.2)])
    prey_d = np.hstack([prey_d, np.full((6, 1), 3.0)])
    prey_d[5, 2] = 2.0
    new, trap = select_trap([S1, S1, S2, S1, S1, S1], prey_g, prey_d,
                            trap=[-1, -1, 1, -1, -1, -1])
    assert new == [S1, S1, S2, S1, S1, S1] and trap == [-1, -1, 1, -1, -1, -1]
    prey_g[:, 1] = 0.5
    new, trap = select_trap([S1] * 6, prey_g, prey_d)
    assert new == [S1, S1, S1, S1, S1, S2] and trap == [-1, -1, -1, -1, -1, 2]


def test_only_dwelt_encircling_predators_trap():
    prey_g, prey_d = outlier_case()
    # the nearest (2) has not dwelt, and 3 is chasing: the next nearest free one, 0
    prey_d[3, 1] = 0.5
    prey_d[0, 1] = 1.2
    new, trap = select_trap([S1, S1, S1, S0, S1, S1], prey_g, prey_d,
                            dwelt=[True, True, False, True, True, True])
    assert new == [S2, S1, S1, S0, S1, S1] and trap == [1, -1, -1, -1, -1, -1]


def test_no_trap_without_a_reachable_outlier():
    prey_g, prey_d = outlier_case()
    # every predator beyond 1.5 r2 of the outlier
    far = prey_d.copy()
    far[:, 1] = 1.5 * P.r2 + 0.1
    assert select_trap([S1] * 6, prey_g, far) == ([S1] * 6, [-1] * 6)
    # the prey within R + r_g of x^g: no outlier
    near = prey_g.copy()
    near[:, 1] = R_OUT
    assert select_trap([S1] * 6, near, prey_d) == ([S1] * 6, [-1] * 6)
    # beyond the reach (trap_reach): let go; at it, trapped
    out = prey_g.copy()
    out[:, 1] = R_FAR + 0.01
    assert select_trap([S1] * 6, out, prey_d) == ([S1] * 6, [-1] * 6)
    out[:, 1] = R_FAR
    assert select_trap([S1] * 6, out, prey_d)[0] == [S1, S1, S2, S1, S1, S1]
    assert select_trap([S1] * 6, out, prey_d, r_far=R_FAR - 0.1)[0] == [S1] * 6
    # unseen by everyone
    unseen = prey_g.copy()
    unseen[:, 1] = INF
    assert select_trap([S1] * 6, unseen, prey_d) == ([S1] * 6, [-1] * 6)


# ------------------------------------------------------------------ attack_turn


def attack_turn(new, dist_g=None, dwelt=None, rr=0, visible_any=True, gap=None,
                open_water=True, waited=False):
    new = np.array(new, dtype=np.int8)
    Pn = new.shape[0]
    dist_g = np.full(Pn, P.r2) if dist_g is None else np.array(dist_g, dtype=np.float64)
    dwelt = np.ones(Pn, np.bool_) if dwelt is None else np.array(dwelt, dtype=np.bool_)
    gap = 2 * math.pi / Pn if gap is None else gap
    return pm.attack_turn(new, dwelt, dist_g, gap, rr, np.full(Pn, P.r2), P.ring_tol,
                          P.gap_tol, visible_any, open_water, waited)


def test_attack_by_turns_on_a_closed_ring():
    assert attack_turn([S1] * 6, rr=7)
    assert attack_turn([S1] * 6, dist_g=[P.r2 + P.ring_tol, P.r2 - P.ring_tol] * 3)


def test_attack_waits_for_open_water_up_to_t_wait():
    assert not attack_turn([S1] * 6, open_water=False)
    assert attack_turn([S1] * 6, open_water=False, waited=True)
    # waiting does not open a ring that is not closed
    assert not attack_turn([S1] * 6, dist_g=[P.r2 + 2 * P.ring_tol] + [P.r2] * 5,
                           open_water=False, waited=True)


def test_open_water_is_a_tight_ring_clear_of_the_walls():
    assert pm.in_open_water(2.5, 0.0, 0.0, 10.0)
    assert pm.in_open_water(2.5, 7.5, -7.5, 10.0)                   # just fits
    assert not pm.in_open_water(2.5, 7.6, 0.0, 10.0)                # by the east wall
    assert not pm.in_open_water(2.5, -1.0, -8.0, 10.0)              # by the south wall
    # a unicycle's square is its turning radius smaller (hunt_edge)
    edge = pm.hunt_edge(10.0, 1.3, 3.0, True)
    assert pm.in_open_water(2.5, 7.0, 0.0, edge) and not pm.in_open_water(2.5, 7.2, 0.0, edge)
    # the same as the ring clipped by no wall along any bearing (orbit)
    bearings = np.linspace(-math.pi, math.pi, 721)
    for gx, gy in [(0.0, 0.0), (7.4, 2.0), (7.6, 2.0), (-3.0, 9.0), (8.0, -8.0)]:
        clipped = min(pm.orbit(2.5, gx, gy, gx + math.cos(a), gy + math.sin(a), 10.0)
                      for a in bearings)
        assert pm.in_open_water(2.5, gx, gy, 10.0) == (clipped == 2.5)


def test_attack_needs_every_predator_on_the_ring():
    for i in range(6):
        d = np.full(6, P.r2)
        d[i] = P.r2 + 1.5 * P.ring_tol
        assert not attack_turn([S1] * 6, dist_g=d)
        d[i] = P.r2 - 1.5 * P.ring_tol
        assert not attack_turn([S1] * 6, dist_g=d)


def test_attack_needs_every_predator_encircling_or_trapping():
    for mode in (S0, S3, RETURN):
        for i in range(6):
            new = [S1] * 6
            new[i] = mode
            assert not attack_turn(new)
    # one that traps, off the ring, does not hold the attack, unless it is the turn's
    d = [P.r2 + 3.0] + [P.r2] * 5
    assert attack_turn([S2] + [S1] * 5, dist_g=d, rr=1)
    assert not attack_turn([S2] + [S1] * 5, dist_g=d, rr=0)


def test_attack_needs_the_turns_predator_to_have_dwelt():
    dwelt = [True] * 6
    dwelt[7 % 6] = False
    assert not attack_turn([S1] * 6, dwelt=dwelt, rr=7)
    # the others' dwell does not matter
    dwelt = [False] * 6
    dwelt[7 % 6] = True
    assert attack_turn([S1] * 6, dwelt=dwelt, rr=7)


def test_no_attack_without_visible_prey():
    assert not attack_turn([S1] * 6, visible_any=False)


def test_attack_needs_the_ring_closed_all_round():
    # the largest gap at most (1 + gap_tol) 2 pi / P: 90 deg for six at gap_tol 0.5
    edge = (1 + P.gap_tol) * 2 * math.pi / 6
    assert attack_turn([S1] * 6, gap=edge)
    assert not attack_turn([S1] * 6, gap=edge * (1 + 1e-9))
    assert not attack_turn([S1] * 6, gap=math.pi)   # an arc on one side


# ------------------------------------------------------------- ring gap and slots


def ring(angles_deg, r=None, centre=(0.0, 0.0)):
    r = P.r2 if r is None else r
    a = np.radians(np.asarray(angles_deg, dtype=float))
    return np.c_[centre[0] + r * np.cos(a), centre[1] + r * np.sin(a)]


@pytest.mark.parametrize("n", [2, 3, 6, 7])
def test_ring_gap_of_an_even_ring(n):
    xp = ring(np.arange(n) * 360.0 / n + 11.0, centre=(1.0, -2.0))
    assert pm.ring_gap(np.ones(n, np.bool_), xp, 1.0, -2.0) == pytest.approx(2 * math.pi / n)


def test_ring_gap_counts_only_the_ringed_and_wraps_round():
    xp = ring([-60.0, -20.0, 20.0, 60.0, 180.0])
    ringed = np.array([True, True, True, True, False])
    assert pm.ring_gap(ringed, xp, 0.0, 0.0) == pytest.approx(math.radians(240.0))
    ringed[4] = True
    assert pm.ring_gap(ringed, xp, 0.0, 0.0) == pytest.approx(math.radians(120.0))
    assert pm.ring_gap(np.array([True] + [False] * 4), xp, 0.0, 0.0) == 2 * math.pi
    # two at the same angle: the gap beyond them is still seen
    xp2 = ring([0.0, 0.0, 90.0])
    assert pm.ring_gap(np.ones(3, np.bool_), xp2, 0.0, 0.0) == pytest.approx(1.5 * math.pi)


def slots(angles_deg, ringed=None):
    xp = ring(angles_deg)
    n = len(angles_deg)
    ringed = np.ones(n, np.bool_) if ringed is None else np.array(ringed, np.bool_)
    return np.array([pm.slot_arc(l, ringed, xp, 0.0, 0.0, P.r2) for l in range(n)])


def test_slots_of_an_even_ring_are_where_the_predators_are():
    np.testing.assert_allclose(slots(np.arange(6) * 60.0 + 25.0), 0.0, atol=1e-12)


def test_slots_spread_a_bunched_ring_evenly_without_crossing():
    angles = np.array([0.0, 10.0, 20.0, 30.0])
    arc = slots(angles)
    # the slots: 90 deg apart, turned to the bunch's mean (15 deg): -120, -30, 60, 150 deg
    target = np.radians(angles) + arc / P.r2
    np.testing.assert_allclose(np.degrees(target), [-120.0, -30.0, 60.0, 150.0], atol=1e-9)
    assert np.all(np.diff(np.degrees(target)) > 0)   # the order is kept: nobody passes
    assert arc.sum() == pytest.approx(0.0, abs=1e-12)  # the fit moves none on average


def test_slots_over_the_ringed_only():
    # predator 2 attacks: the other three re-space 120 deg apart
    arc = slots([0.0, 90.0, 180.0, 270.0], ringed=[True, True, False, True])
    target = np.degrees(np.radians([0.0, 90.0, 270.0]) + arc[[0, 1, 3]] / P.r2)
    gaps = np.diff(np.sort(np.mod(target, 360.0)))
    np.testing.assert_allclose(np.r_[gaps, 360.0 - gaps.sum()], 120.0, atol=1e-9)
    assert slots([40.0, 200.0], ringed=[True, False])[0] == 0.0   # alone: no slot


# ----------------------------------------------------------- encircle_direction


def test_encircle_direction_turns_toward_the_emptier_side():
    # predator 0 at (0, -3) faces x^g = origin (+y); the others are on its left (x < 0)
    xp = np.array([[0.0, -3.0], [-2.0, -2.0], [-2.5, 0.5]])
    assert pm.encircle_direction(0, xp, 0.0, 0.0, -1.0) == 1.0
    # counter-clockwise about x^g from (0, -r2) heads to +x, the empty right-hand side
    v = pm.encircle(0.0, -P.r2, 0.0, 0.0, 1.0, P.r2, P.k_rad, 0.0, P.k_slot, True)
    np.testing.assert_allclose(v, [1.0, 0.0], atol=1e-15)
    # mirrored: the others on its right, clockwise
    assert pm.encircle_direction(0, xp * [-1, 1], 0.0, 0.0, 1.0) == -1.0


def test_encircle_direction_tie_uses_the_draw():
    alone = np.array([[0.0, -3.0]])
    assert pm.encircle_direction(0, alone, 0.0, 0.0, -1.0) == -1.0
    assert pm.encircle_direction(0, alone, 0.0, 0.0, 1.0) == 1.0
    # one on each side, and one straight ahead (on the line: neither side)
    xp = np.array([[0.0, -3.0], [-1.0, -1.0], [1.0, -1.0], [0.0, 2.0]])
    assert pm.encircle_direction(0, xp, 0.0, 0.0, -1.0) == -1.0
    assert pm.encircle_direction(0, xp, 0.0, 0.0, 1.0) == 1.0


def test_encircle_direction_counts_each_side():
    # predator 1 at (3, 0) faces -x; left is -y. Two below (left), one above (right)
    xp = np.array([[1.0, -1.0], [3.0, 0.0], [2.0, -2.0], [0.0, 1.0]])
    assert pm.encircle_direction(1, xp, 0.0, 0.0, -1.0) == 1.0
    xp[3] = [0.0, -1.5]
    assert pm.encircle_direction(1, xp, 0.0, 0.0, -1.0) == 1.0   # 3 left, 0 right
    xp = np.array([[1.0, 1.0], [3.0, 0.0], [2.0, 2.0], [0.0, -1.0]])
    assert pm.encircle_direction(1, xp, 0.0, 0.0, 1.0) == -1.0   # 1 left, 2 right


# ------------------------------------------------------------------ select_target


def test_select_target_by_state():
    vn = np.array([2, 5, 7], dtype=np.int64)
    vg = np.array([1.0, 4.0, 2.5])       # prey 5 farthest from x^g
    vd = np.array([3.0, 2.0, 0.5])       # prey 7 nearest the predator
    assert pm.select_target(S2, 9, 0, 3, vn, vg, vd) == 9     # the trapped outlier
    assert pm.select_target(S3, -1, 0, 3, vn, vg, vd) == 7    # the nearest
    for mode in (S0, S1):
        assert pm.select_target(mode, -1, 0, 3, vn, vg, vd) == 5   # the farthest
    assert pm.select_target(RETURN, -1, 0, 3, vn, vg, vd) == -1
    for mode in (S0, S1, S2, S3):
        assert pm.select_target(mode, 9, 1, 1, vn, vg, vd) == -1   # sees none


def test_select_target_ties_and_slices():
    vn = np.array([0, 2, 5, 7], dtype=np.int64)
    vg = np.array([9.0, 3.0, 3.0, 1.0])
    vd = np.array([0.1, 2.0, 2.0, 4.0])
    # the slice [1:4] of another predator's entries; ties to the first listed
    assert pm.select_target(S0, -1, 1, 4, vn, vg, vd) == 2
    assert pm.select_target(S3, -1, 1, 4, vn, vg, vd) == 2


# ------------------------------------------------------------- Table I directions


def test_chase_points_at_the_centre_without_lead():
    np.testing.assert_allclose(pm.chase(3.0, 4.0, 0.0, 0.0, 0.5, -0.2, 0.0, 1.0),
                               [-0.6, -0.8], rtol=1e-15)
    assert pm.chase(1.0, 1.0, 1.0, 1.0, 0.0, 0.0, 5.0, 1.0) == (0.0, 0.0)


def test_chase_heads_for_where_it_meets_the_school():
    # school at the origin moving +y at 0.6 m/s, the predator at (4, 0) at 1 m/s: they
    # meet at (0, 3) after 5 s (|(0, 3) - (4, 0)| = 5), the lead cap 8 s
    np.testing.assert_allclose(pm.chase(4.0, 0.0, 0.0, 0.0, 0.0, 0.6, 8.0, 1.0), [-0.8, 0.6],
                               rtol=1e-14)
    # capped at t_lead = 2.5 s: the aim is (0, 1.5)
    np.testing.assert_allclose(pm.chase(4.0, 0.0, 0.0, 0.0, 0.0, 0.6, 2.5, 1.0),
                               [-4.0 / 4.272, 1.5 / 4.272], rtol=1e-4)


@pytest.mark.parametrize("d, vg, v, want", [
    ((4.0, 0.0), (0.0, 0.6), 1.0, 5.0),            # faster pursuer: 16 + 0.36 T^2 = T^2
    ((-4.0, 0.0), (0.0, 0.6), 1.0, 5.0),           # the same from the other side
    ((3.0, 0.0), (-1.0, 0.0), 1.0, 1.5),           # head on, as fast: 3 - T = T
    ((3.0, 0.0), (1.0, 0.0), 1.0, math.inf),       # as fast, drawing away: never
    ((3.0, 0.0), (2.0, 0.0), 1.0, math.inf),       # faster, drawing away: never
    ((3.0, 0.0), (-2.0, 0.0), 1.0, 1.0),           # faster, closing head on: 3 - 2T = T
    ((0.0, 0.0), (1.0, 1.0), 1.0, 0.0),            # already there
])
def test_intercept_time_solves_the_meeting(d, vg, v, want):
    T = pm.intercept_time(*d, *vg, v)
    assert T == pytest.approx(want, rel=1e-12)
    if math.isfinite(T):  # the closed form: where the target is then, the pursuer too
        assert math.hypot(d[0] + T * vg[0], d[1] + T * vg[1]) == pytest.approx(v * T)


@pytest.mark.parametrize("c2", [1.0, -1.0])
def test_encircle_on_the_orbit_is_tangential(c2):
    for a in np.linspace(-3, 3, 13):
        p = P.r2 * np.array([math.cos(a), math.sin(a)])
        v = pm.encircle(p[0], p[1], 0.0, 0.0, c2, P.r2, P.k_rad, 0.0, P.k_slot, True)
        np.testing.assert_allclose(v, c2 * np.array([-math.sin(a), math.cos(a)]), atol=1e-14)


def test_encircle_with_a_slot_is_saturated_and_stops_there():
    # on the orbit at its slot: no motion; an arc ahead: along the orbit, proportionally
    assert pm.encircle(P.r2, 0.0, 0.0, 0.0, 1.0, P.r2, P.k_rad, 0.0, P.k_slot, False) == \
        (0.0, 0.0)
    arc = 0.2 / P.k_slot
    np.testing.assert_allclose(
        pm.encircle(P.r2, 0.0, 0.0, 0.0, 1.0, P.r2, P.k_rad, arc, P.k_slot, False),
        [0.0, 0.2], atol=1e-15)
    np.testing.assert_allclose(
        pm.encircle(P.r2, 0.0, 0.0, 0.0, 1.0, P.r2, P.k_rad, -arc, P.k_slot, False),
        [0.0, -0.2], atol=1e-15)
    # far off both: a unit vector, tangential and radial terms in proportion
    v = pm.encircle(P.r2 + 1.0, 0.0, 0.0, 0.0, 1.0, P.r2, P.k_rad, 2.0, P.k_slot, False)
    np.testing.assert_allclose(v, u([-P.k_rad, 2.0 * P.k_slot]), rtol=1e-14)


def test_encircle_radial_term_closed_form():
    for r in (P.r2 + 1.0, P.r2 - 1.0, 0.5):
        v = pm.encircle(r, 0.0, 0.0, 0.0, 1.0, P.r2, P.k_rad, 0.0, P.k_slot, True)
        np.testing.assert_allclose(v, u([P.k_rad * (P.r2 - r), 1.0]), rtol=1e-14)
    alone = (1.0, P.r2, P.k_rad, 0.0, P.k_slot, True)
    assert pm.encircle(P.r2 + 1.0, 0.0, 0.0, 0.0, *alone)[0] < 0   # pulled in
    assert pm.encircle(P.r2 - 1.0, 0.0, 0.0, 0.0, *alone)[0] > 0   # pushed out
    # about an off-origin centre, clockwise
    v = pm.encircle(1.0, 2.0 + P.r2, 1.0, 2.0, -1.0, P.r2, P.k_rad, 0.0, P.k_slot, True)
    np.testing.assert_allclose(v, [1.0, 0.0], atol=1e-15)


def test_attack_intercepts_the_predicted_target():
    # aimed t_intercept ahead: w + t_i v_w = (1, 0) + 0.1 (0, 10) = (1, 1)
    v = pm.attack(0.0, 0.0, 1.0, 0.0, 0.0, 10.0, 0.1)
    np.testing.assert_allclose(v, u([1.0, 1.0]), rtol=1e-15)
    np.testing.assert_allclose(pm.attack(0.0, 0.0, 1.0, 0.0, 0.0, 1.0, 2.0), u([1.0, 2.0]),
                               rtol=1e-15)
    # t_intercept = 0: straight at the estimate
    np.testing.assert_allclose(pm.attack(0.0, 0.0, 1.0, 0.0, 0.0, 1.0, 0.0), [1.0, 0.0])
    np.testing.assert_allclose(pm.attack(1.0, 1.0, 4.0, 5.0, 0.0, 0.0, 0.1), [0.6, 0.8],
                               rtol=1e-15)


def test_go_home_is_a_saturated_approach():
    np.testing.assert_allclose(pm.go_home(0.2, 0.0, 0.0, 0.0), [-0.2, 0.0], rtol=1e-15)
    np.testing.assert_allclose(pm.go_home(3.0, 4.0, 0.0, 0.0), [-0.6, -0.8], rtol=1e-15)
    assert pm.go_home(1.0, 1.0, 1.0, 1.0) == (0.0, 0.0)


# ------------------------------------------------------------------ trap_outlier

W = np.array([3.0, 0.0])    # the outlier; the school's x^g at the origin


def trap_dir(xp, rule, w=W, g=(0.0, 0.0)):
    return np.array(pm.trap_outlier(xp[0], xp[1], w[0], w[1], g[0], g[1], P.r3, rule))


def test_trap_backs_off_when_close_and_circles_between_r3_and_one_and_a_half():
    for rule in (pm.C3_AWAY, pm.C3_PRINTED):
        close = W + [0.0, 0.9 * P.r3]
        np.testing.assert_allclose(trap_dir(close, rule), [0.0, 1.0], atol=1e-15)
        for d in (P.r3, 1.5 * P.r3, 1.2 * P.r3):   # tangential
            v = trap_dir(W + [0.0, d], rule)
            assert abs(v[1]) < 1e-15 and abs(abs(v[0]) - 1.0) < 1e-15


def test_trap_printed_approaches_from_afar_straight_at_the_outlier():
    far = W + [0.0, 1.5 * P.r3 + 0.1]
    np.testing.assert_allclose(trap_dir(far, pm.C3_PRINTED), [0.0, -1.0], atol=1e-15)


@pytest.mark.parametrize("d, angle", [(1.6, 1.0), (3.0, 1.5), (5.0, -0.4), (2.2, -2.0)])
def test_trap_away_from_afar_makes_for_the_tangent_on_the_far_side(d, angle):
    # seen from w the school is at angle pi, the far side at 0; the predator at pi - angle,
    # beyond 1.5 r3: its line of flight touches the circle of radius 1.5 r3 about w
    rel = d * P.r3 * np.array([math.cos(math.pi - angle), math.sin(math.pi - angle)])
    v = trap_dir(W + rel, pm.C3_AWAY)
    assert abs(np.linalg.norm(v) - 1.0) < 1e-14
    miss = abs(rel[0] * v[1] - rel[1] * v[0])      # distance of w from the line
    assert abs(miss - 1.5 * P.r3) < 1e-12 and rel @ v < 0   # ahead, not behind
    rate = rel[0] * v[1] - rel[1] * v[0]
    assert np.sign(rate) == -np.sign(rel[1])       # the short way round to 0


@pytest.mark.parametrize("d, angle", [(1.2, 0.0), (0.5, 0.9), (2.0, -1.0), (4.0, 0.3)])
def test_trap_away_drives_from_behind_to_the_driving_point(d, angle):
    # within 60 deg of the far side: steer to w + r3 u(w - x^g), whatever the distance
    rel = d * P.r3 * np.array([math.cos(angle), math.sin(angle)])
    b = W + P.r3 * u(W)
    np.testing.assert_allclose(trap_dir(W + rel, pm.C3_AWAY), u(b - W - rel), atol=1e-15)


@pytest.mark.parametrize("angle", [0.3, 1.5, 2.0, -0.7, -2.0])
def test_trap_c3_away_circles_the_short_way_to_the_far_side(angle):
    # the predator at pi - angle, more than 60 deg from the far side: it circles
    rel = 1.2 * P.r3 * np.array([math.cos(math.pi - angle), math.sin(math.pi - angle)])
    v = trap_dir(W + rel, pm.C3_AWAY)
    rate = rel[0] * v[1] - rel[1] * v[0]          # angular rate about w
    # above the axis the short way to 0 is clockwise, below counter-clockwise
    assert np.sign(rate) == -np.sign(rel[1])
    assert abs(rel @ v) < 1e-14                    # tangential


@pytest.mark.parametrize("angle", [0.3, 1.5, 2.8, -0.7, -2.5])
def test_trap_c3_printed_is_table_one_sign(angle):
    rel = 1.2 * P.r3 * np.array([math.cos(math.pi - angle), math.sin(math.pi - angle)])
    xp = W + rel
    v = trap_dir(xp, pm.C3_PRINTED)
    # Table I: c3 = sign((w - x^g)^T (x^p - w)^perp), v = c3 u((w - x^p)^perp)
    c3 = np.sign((W - 0.0) @ np.array([-rel[1], rel[0]]))
    z = W - xp
    np.testing.assert_allclose(v, c3 * u([-z[1], z[0]]), atol=1e-15)
    # it circles toward the school side (pi)
    assert np.sign(rel[0] * v[1] - rel[1] * v[0]) == np.sign(rel[1])


def test_trap_c3_rules_circle_opposite_ways_out_of_the_drive_cone():
    rng = np.random.default_rng(5)
    n = 0
    while n < 30:
        w, g = rng.uniform(-4, 4, (2, 2))
        rel = 1.2 * P.r3 * u(rng.normal(size=2))
        if rel @ u(w - g) >= 0.5 * np.linalg.norm(rel):
            continue                                # behind: the away rule drives
        xp, n = w + rel, n + 1
        a, b = trap_dir(xp, pm.C3_AWAY, w, g), trap_dir(xp, pm.C3_PRINTED, w, g)
        np.testing.assert_allclose(a, -b, atol=1e-15)


# ------------------------------------------------------------- desired_direction


def test_desired_direction_dispatches_by_state():
    px, py, gx, gy, wx, wy, vwx, vwy, hx, hy = 1.0, -2.0, 0.5, 0.3, 2.0, -1.5, 0.2, 0.4, \
        4.0, -4.0
    vgx, vgy, c2, arc, dt = 0.3, -0.1, -1.0, 0.7, 0.1

    def dd(mode, rule=pm.C3_AWAY, alone=False):
        return pm.desired_direction(mode, px, py, gx, gy, vgx, vgy, wx, wy, vwx, vwy, hx, hy,
                                    c2, arc, alone, P.r2, P.k_rad, P.k_slot, P.t_lead, 1.1,
                                    P.r3, rule, dt)

    assert dd(S0) == pm.chase(px, py, gx, gy, vgx, vgy, P.t_lead, 1.1)
    for alone in (False, True):
        assert dd(S1, alone=alone) == pm.encircle(px, py, gx, gy, c2, P.r2, P.k_rad, arc,
                                                  P.k_slot, alone)
    for rule in (pm.C3_AWAY, pm.C3_PRINTED):
        assert dd(S2, rule) == pm.trap_outlier(px, py, wx, wy, gx, gy, P.r3, rule)
    assert dd(S3) == pm.attack(px, py, wx, wy, vwx, vwy, dt)
    assert dd(RETURN) == pm.go_home(px, py, hx, hy)


# ------------------------------------------------------- spacing, separation, velocity


def pod(xp, p):
    xp = np.asarray(xp, dtype=np.float64)
    ptr, idx, dist = csr(xp, np.inf)
    everyone = np.ones(xp.shape[0], dtype=np.bool_)
    return np.array(spacing_separation(p, xp, ptr, idx, dist, everyone, P.r_p, P.r_p, P.r_sep))


def test_pod_spacing_has_rest_length_r_p_and_is_averaged():
    # neighbours at 1.0 (east) and 2.0 (north), one beyond r_p
    out = pod([[0.0, 0.0], [1.0, 0.0], [0.0, 2.0], [-P.r_p - 0.1, 0.0]], 0)
    want = ((1.0 - P.r_p) * np.array([1, 0]) + (2.0 - P.r_p) * np.array([0, 1])) / 2
    np.testing.assert_allclose(out[:2], want, atol=1e-15)
    # at the rest length: no spring
    np.testing.assert_allclose(pod([[0.0, 0.0], [P.r_p, 0.0]], 0)[:2], 0.0, atol=1e-15)
    np.testing.assert_array_equal(pod([[0.0, 0.0], [9.0, 0.0]], 0), 0.0)   # alone


def test_pod_separation_is_summed_within_r_sep():
    out = pod([[0.0, 0.0], [0.5, 0.0], [0.0, -0.3], [0.0, P.r_sep]], 0)
    want = -((P.r_sep - 0.5) * np.array([1, 0]) + (P.r_sep - 0.3) * np.array([0, -1]))
    np.testing.assert_allclose(out[2:], want, atol=1e-15)
    one = pod([[0.0, 0.0], [0.5, 0.0]], 0)[2:]
    three = pod([[0.0, 0.0]] + [[0.5, 0.0]] * 3, 0)[2:]
    np.testing.assert_allclose(three, 3 * one, atol=1e-15)


def test_pod_coincident_predators_use_the_tie_direction():
    xp = np.zeros((3, 2))
    for p in range(3):
        out = pod(xp, p)
        assert np.isfinite(out).all()
        want = -sum(P.r_sep * np.array(tie_direction(p, l)) for l in range(3) if l != p)
        np.testing.assert_allclose(out[2:], want, atol=1e-15)


def test_velocity_eq1():
    v = pm.velocity(1.0, 0.0, -0.5, 0.2, 0.1, 0.1, False, 0.5, 0.4, 3.0, 10.0)
    np.testing.assert_allclose(v, [0.5 - 0.2 + 0.3, 0.08 + 0.3], rtol=1e-14)
    # clipped
    v = pm.velocity(1.0, 0.0, 1.0, 0.0, 0.0, 0.0, False, P.lambda_, P.gamma, P.gamma_sep,
                    P.v_max)
    np.testing.assert_allclose(v, [P.v_max, 0.0], rtol=1e-15)


def test_velocity_going_home_drops_the_spring_keeps_separation():
    v = pm.velocity(0.1, 0.0, -0.5, 0.2, 0.0, 0.1, True, 1.0, 0.4, 3.0, 10.0)
    np.testing.assert_allclose(v, [0.1, 0.3], rtol=1e-14)


# ------------------------------------------------------------- the transition table


def test_transition_makes_exactly_the_tables_edges():
    # every input combination around the guards' thresholds (r_g 2.5, r1 4, r_lost 6)
    # under either after_attack rule
    made = set()
    for old, dwelt, gone, trapped_g, done, dist_g, after in itertools.product(
            range(5), (False, True), (False, True), (1.0, 3.0, INF), (False, True),
            (2.0, 5.0, 7.0), (pm.AFTER_CHASE, pm.AFTER_NEAR)):
        new, _ = pm.transition(np.int8(old), dwelt, gone, trapped_g, done, dist_g, P.r_g,
                               P.r1, P.r_lost, after)
        if new != old:
            made.add((old, int(new)))
    table = {(a, b) for a, b, _ in pm.TRANSITIONS}
    # the rest of the table: S1 -> S2 (select_trap), S1 -> S3 (attack_turn), -> RETURN
    others = {(S1, S2), (S1, S3)} | {(a, RETURN) for a in (S0, S1, S2, S3)}
    assert made == table - others
    assert len(table) == len(pm.TRANSITIONS)   # one row per edge


@pytest.mark.parametrize("px, py, vx, vy, want", [
    (0.0, 0.0, 1.0, -1.0, (1.0, -1.0)),        # far from every edge: untouched
    (9.5, 0.0, 1.0, 0.5, (0.5, 0.5)),          # half the wall left: outward part halved
    (9.5, 0.0, -1.0, 0.5, (-1.0, 0.5)),        # heading in: kept
    (-9.75, 9.9, -1.0, 1.0, (-0.25, 0.1)),     # a corner: both outward parts faded
    (10.2, 0.0, 1.0, 0.3, (0.0, 0.3)),         # beyond the edge: no way further out
])
def test_inside_fades_the_outward_velocity_within_the_wall(px, py, vx, vy, want):
    assert pm.inside(px, py, vx, vy, 10.0, 1.0) == pytest.approx(want, abs=1e-12)


def _tight(mode, dist_g, gap, tight=False):
    return pm.tightens(tight, np.array(mode, dtype=np.int8), np.array(dist_g, dtype=float),
                       gap, np.full(len(mode), P.r1), P.ring_tol, P.gap_tol)


def test_the_ring_tightens_once_the_whole_pod_is_on_the_wide_orbit_and_even():
    even = 2 * math.pi / 3
    assert _tight([S1] * 3, [P.r1] * 3, even)
    assert _tight([S1] * 3, [P.r1 + P.ring_tol, P.r1 - P.ring_tol, P.r1], even)
    # not yet: one off the orbit, one still chasing, the ring uneven
    assert not _tight([S1] * 3, [P.r1, P.r1, P.r1 + 1.1 * P.ring_tol], even)
    assert not _tight([S1, S1, S0], [P.r1] * 3, even)
    # one that traps, off the orbit, does not hold it
    assert _tight([S1, S1, S2], [P.r1, P.r1, 0.5], even)
    assert not _tight([S1] * 3, [P.r1] * 3, (1 + 1.01 * P.gap_tol) * even)


def test_a_tight_ring_stays_tight_until_the_pod_chases_or_goes_home():
    even = 2 * math.pi / 3
    # an attack, a trap, a ring off the wide orbit, a predator that lost the school:
    # still tight, until the whole pod chases or goes home
    assert _tight([S3, S1, S2], [0.5, 2.5, 2.5], 2 * math.pi, tight=True)
    assert _tight([S3, S0, S1], [0.5, 2.5, 2.5], even, tight=True)
    assert not _tight([S0] * 3, [P.r1] * 3, even, tight=True)
    assert not _tight([S0, RETURN, S0], [P.r1] * 3, even, tight=True)
    assert not _tight([RETURN] * 3, [P.r1] * 3, even, tight=True)


# ------------------------------------------------------------------------ orbit


def _orbit(r, gx, gy, bearing_deg, arena=10.0):
    a = math.radians(bearing_deg)
    return pm.orbit(r, gx, gy, gx + 3.0 * math.cos(a), gy + 3.0 * math.sin(a), arena)


def test_orbit_is_cut_only_along_the_bearings_a_wall_is_on():
    assert _orbit(2.5, 0.0, 0.0, 37.0) == 2.5                       # open water
    # by the east wall, 1.5 m off: cut toward it, whole on the open side
    assert _orbit(2.5, 8.5, 0.0, 0.0) == pytest.approx(1.5)
    assert _orbit(2.5, 8.5, 0.0, 45.0) == pytest.approx(1.5 * math.sqrt(2.0))
    assert _orbit(2.5, 8.5, 0.0, 90.0) == 2.5
    assert _orbit(2.5, 8.5, 0.0, 180.0) == 2.5
    # in a corner, 3 m from the west wall and 2 m from the north: the nearer wall cuts
    assert _orbit(4.0, -7.0, 8.0, 90.0) == pytest.approx(2.0)
    assert _orbit(4.0, -7.0, 8.0, 180.0) == pytest.approx(3.0)
    assert _orbit(4.0, -7.0, 8.0, 135.0) == pytest.approx(2.0 * math.sqrt(2.0))
    assert _orbit(4.0, -7.0, 8.0, -90.0) == 4.0
    # never negative; a predator at x^g itself has no bearing: the whole radius
    assert _orbit(4.0, 0.0, 10.5, 90.0) == 0.0
    assert pm.orbit(2.5, 8.5, 0.0, 8.5, 0.0, 10.0) == 2.5


def test_room_is_the_ray_to_the_edge_along_the_bearing():
    assert pm.room(8.5, 0.0, 9.0, 0.0, 10.0) == pytest.approx(1.5)
    assert pm.room(8.5, 0.0, 8.0, 0.0, 10.0) == pytest.approx(18.5)
    assert pm.room(0.0, 0.0, 1.0, 1.0, 10.0) == pytest.approx(10.0 * math.sqrt(2.0))
    assert pm.room(0.0, 10.5, 0.0, 11.0, 10.0) == 0.0               # beyond the edge
    assert pm.room(1.0, 1.0, 1.0, 1.0, 10.0) == math.inf            # no bearing


def test_ring_radius_forms_wide_tightens_in_open_water_and_herds_by_a_wall():
    r1, r2, herd = P.r1, P.r2, 2.9
    for rm in (0.5, 3.0, 100.0):
        assert pm.ring_radius(False, True, False, r1, r2, rm, herd) == r1  # forming
        assert pm.ring_radius(True, True, False, r1, r2, rm, herd) == r2   # open water
        assert pm.ring_radius(True, False, True, r1, r2, rm, herd) == r2   # waited
    # formed, by a wall: wide where the wall leaves room, herding where it is nearer
    assert pm.ring_radius(True, False, False, r1, r2, r1, herd) == r1
    assert pm.ring_radius(True, False, False, r1, r2, 0.99 * r1, herd) == herd


def test_a_ring_by_a_wall_is_closed_on_each_predators_own_orbit():
    # three predators about a school 1.5 m off the east wall: the one toward the wall on
    # its cut orbit, the two others on the whole one
    gx, bearings = 8.5, (0.0, 120.0, 240.0)
    orbits = np.array([_orbit(P.r2, gx, 0.0, a) for a in bearings])
    mode = np.array([S1] * 3, dtype=np.int8)
    even = 2 * math.pi / 3
    assert orbits[0] == pytest.approx(1.5) and orbits[1] == orbits[2] == P.r2
    assert pm.ring_closed(mode, orbits, even, orbits, P.ring_tol, P.gap_tol)
    # held at the whole radius toward the wall, it would be beyond the edge: not on it
    off = orbits.copy()
    off[0] = P.r2 + 1.1 * P.ring_tol
    assert not pm.ring_closed(mode, off, even, orbits, P.ring_tol, P.gap_tol)


def test_hunt_edge_leaves_a_unicycle_its_turning_radius():
    assert pm.hunt_edge(10.0, 1.3, 3.0, False) == 10.0
    assert pm.hunt_edge(10.0, 1.3, 3.0, True) == pytest.approx(10.0 - 1.3 / 3.0)
