"""Kills, escapes, the clock and the end of an episode (MODEL.md §4.7)."""

import math
from fractions import Fraction

import numpy as np
import pytest

from baitball.config import Prey
from baitball.models import events as ev

R_KILL = Prey().r_kill


def test_end_reason_codes():
    assert ev.END_REASONS[ev.RUNNING] == "running"
    assert ev.END_REASONS[ev.RESOLVED] == "resolved"
    assert ev.END_REASONS[ev.T_MAX] == "t_max"


# ------------------------------------------------------------------ first_kills


def first_kills(cands, n_prey):
    """``cands[p]``: (prey, distance) pairs of predator ``p``."""
    cptr = np.cumsum([0] + [len(c) for c in cands]).astype(np.int64)
    cn = np.array([n for c in cands for n, _ in c] or [0], dtype=np.int64)
    kd = np.array([d for c in cands for _, d in c] or [np.inf], dtype=np.float64)
    best = np.full(n_prey, np.inf)
    who = np.zeros(n_prey, dtype=np.int64)
    ev.first_kills(cptr, cn, kd, best, who)
    return best.tolist(), who.tolist()


def test_first_kills_least_distance_and_its_predator():
    best, who = first_kills([[(0, 0.5), (2, 0.1)], [(0, 0.2), (1, 3.0)], [(2, 0.3)]], 4)
    assert best == [0.2, 3.0, 0.1, np.inf]
    assert who == [1, 1, 0, 0]


def test_first_kills_tie_goes_to_the_first_predator():
    best, who = first_kills([[], [(0, 0.2)], [(0, 0.2)], [(0, 0.1), (1, 0.1)], [(1, 0.1)]], 2)
    assert best == [0.1, 0.1] and who == [3, 3]
    _, who = first_kills([[(0, 0.2)], [(0, 0.2)]], 1)
    assert who == [0]


# ------------------------------------------------------------ killed, outside, at


def test_killed_within_r_kill_when_in_play():
    assert ev.killed(True, 0.1, R_KILL)
    assert ev.killed(True, R_KILL, R_KILL)
    assert not ev.killed(True, np.nextafter(R_KILL, 1.0), R_KILL)
    assert not ev.killed(True, np.inf, R_KILL)
    # a prey out of play (dead or escaped) is never killed
    assert not ev.killed(False, 0.0, R_KILL)


@pytest.mark.parametrize("x, y, out", [
    (0.0, 0.0, False), (10.0, 10.0, False), (-10.0, 3.0, False),   # the edge is inside
    (10.000001, 0.0, True), (0.0, -10.5, True), (-11.0, 11.0, True), (9.0, 10.2, True),
])
def test_outside_the_square_arena(x, y, out):
    assert ev.outside(x, y, 10.0) == out


def test_at_within_tolerance():
    assert ev.at(6.0, 6.0, 6.0, 6.0, 0.0)
    assert ev.at(9.0, 10.0, 6.0, 6.0, 5.0)        # distance 5 exactly
    assert not ev.at(9.0, 10.0, 6.0, 6.0, np.nextafter(5.0, 0.0))
    assert ev.at(6.1, 5.9, 6.0, 6.0, 0.15)
    assert not ev.at(0.0, 0.0, 1.0, 1.0, 1.4)


# ------------------------------------------------------------------------ clock


def test_clock_is_exact_for_tenths():
    assert ev.clock(3, 0.1) == 0.3
    assert 3 * 0.1 != 0.3                          # what a product would give
    assert sum([0.1] * 3) != 0.3                   # and a running sum


@pytest.mark.parametrize("dt, den", [(0.1, 10), (0.05, 20), (0.01, 100), (0.25, 4)])
def test_clock_has_no_drift(dt, den):
    # every step count gives the correctly rounded decimal time n / den
    for n in list(range(0, 2000)) + [29999, 30000, 100000, 3_000_000]:
        assert ev.clock(n, dt) == float(Fraction(n, den)), n


# ------------------------------------------------------------------ hunt_on


def test_the_hunt_is_on_while_prey_are_in_play_and_the_pod_has_time():
    assert ev.hunt_on(True, 0.0, 200.0) and ev.hunt_on(True, 199.9, 200.0)
    assert not ev.hunt_on(True, 200.0, 200.0)                       # the pod's time is up
    assert not ev.hunt_on(True, 200.0 - 1e-12, 200.0)               # clock round-off
    assert not ev.hunt_on(False, 10.0, 200.0)                       # none left in play


# ------------------------------------------------------------------ end_reason


def test_end_reason_resolved_needs_all_three():
    assert ev.end_reason(False, True, True, 50.0, 300.0) == ev.RESOLVED
    assert ev.end_reason(True, True, True, 50.0, 300.0) == ev.RUNNING
    assert ev.end_reason(False, False, True, 50.0, 300.0) == ev.RUNNING
    assert ev.end_reason(False, True, False, 50.0, 300.0) == ev.RUNNING


def test_end_reason_at_the_time_limit():
    assert ev.end_reason(True, False, False, 300.0, 300.0) == ev.T_MAX
    assert ev.end_reason(True, False, False, 300.0 - 1e-12, 300.0) == ev.T_MAX
    assert ev.end_reason(True, False, False, 299.9, 300.0) == ev.RUNNING
    # resolved at the last step counts as resolved
    assert ev.end_reason(False, True, True, 300.0, 300.0) == ev.RESOLVED


def test_food_reach_is_food_tol_until_the_school_outgrows_it():
    # R(n) = r sqrt(n sqrt(3) / (2 pi)): hexagonal packing, sqrt(3) r^2 / 2 a prey
    from baitball.models.events import food_reach
    assert food_reach(1, 1.0, 1.5) == 1.5
    assert food_reach(3, 1.0, 1.5) == 1.5        # R(3) + 0.5 = 1.41
    R32 = math.sqrt(32 * math.sqrt(3) / (2 * math.pi))
    assert food_reach(32, 1.0, 1.5) == pytest.approx(R32 + 0.5)
    assert food_reach(32, 2.0, 1.5) == pytest.approx(2 * R32 + 1.0)   # scales with r
