"""The story figures of summary.json (metrics.Monitor), on closed forms and built states."""

from __future__ import annotations

import numpy as np
import pytest

from baitball.config import load_config
from baitball.engine import init
from baitball.metrics import (SIDES, Monitor, escape_side, largest_gap_deg, summary,
                              tight_radius)
from baitball.models.predators import RETURN, S0, S1, S2, S3
from baitball.models.spacing import school_radius


def _ring(angles_deg, r=2.0, centre=(1.0, -1.0)):
    a = np.radians(angles_deg)
    return np.c_[centre[0] + r * np.cos(a), centre[1] + r * np.sin(a)], np.array(centre)


@pytest.mark.parametrize("n", [2, 3, 6, 11])
def test_an_even_ring_leaves_360_over_n(n):
    pts, c = _ring(np.arange(n) * 360.0 / n + 17.0)
    assert largest_gap_deg(pts, c) == pytest.approx(360.0 / n)


def test_the_largest_gap_of_an_arc_wraps_round():
    # an arc of 120 deg on the east side: the gap is the other 240, across the wrap
    pts, c = _ring([-60.0, -20.0, 20.0, 60.0])
    assert largest_gap_deg(pts, c) == pytest.approx(240.0)
    assert largest_gap_deg(pts[:1], c) == 360.0


@pytest.mark.parametrize("x, y, side", [(-10.2, 3.0, "west"), (10.1, -9.9, "east"),
                                        (2.0, -10.3, "south"), (-4.0, 10.6, "north")])
def test_escape_side(x, y, side):
    assert SIDES[escape_side(x, y)] == side


def test_monitor_records_attack_starts_escapes_and_rechases():
    cfg = load_config("paper", overrides=["prey.count=3", "predators.count=4"])
    _, old = init(cfg, [0])
    old.pos[0, :3] = [[1.5, 2.5], [2.5, 2.5], [2.0, 4.0]]   # school centre (2, 3)
    old.mode[0] = S1
    old.xg[0] = [2.0, 3.0]  # the pod's estimate on the school
    old.pos[0, 3:] = [[4.0, 3.0], [2.0, 5.0], [0.0, 3.0], [2.0, 1.0]]  # even: 90 deg
    mon = Monitor(cfg, old)
    new = old.copy()
    new.t[0] = old.t[0] + cfg.sim.dt
    new.attacks[0] = 1
    new.mode[0] = [S3, S1, S1, S1]
    new.escaped[0, 2] = True
    new.pos[0, 2] = [2.0, cfg.sim.arena + 0.1]  # out by the north edge
    mon.update(old, new)
    (start,) = mon.attack_starts[0]
    assert start["ring_gap_deg"] == pytest.approx(90.0)
    assert start["edge_distance"] == pytest.approx(cfg.sim.arena - 3.0)
    assert mon.escape_sides[0].tolist() == [0, 0, 0, 1]
    assert mon.rechase[0] == 0.0  # no attack had started before this step
    # the next step: two predators chase again after the attack
    newer = new.copy()
    newer.t[0] += cfg.sim.dt
    newer.mode[0] = [S0, S0, S1, S1]
    mon.update(new, newer)
    assert mon.rechase[0] == pytest.approx(2 * cfg.sim.dt)
    story = summary(cfg, newer, mon, 0, 0)["story"]
    assert story["ring_closed_share"] == 1.0
    assert start["ring_radius"] == cfg.predators.r2  # a school of 3 clears the tight ring
    assert story["first_attack_open_water"] == (cfg.sim.arena - 3.0 >= cfg.predators.r2)
    assert story["escapes_west_share"] == 0.0


@pytest.mark.parametrize("n, reach, clear", [(60, 3.0, 0.35), (60, 4.0, 0.35),
                                             (60, 1.0, 0.35), (6, 4.0, 0.35),
                                             (60, 4.0, None)])
def test_tight_radius_clears_the_school_in_play(n, reach, clear):
    # n prey evenly on a circle of radius reach about the pod's estimate, one prey
    # escaped far out: the ring's radius clears the reach (at most the packing radius
    # of the count, R(n)) by ring_clear, as far as the pod holds a ring, and is never
    # less than r2; r2 when unset
    cfg = load_config("paper", overrides=[f"prey.count={n + 1}", "prey.start.center=[0,0]",
                                          f"predators.ring_clear={clear or 'null'}"])
    _, st = init(cfg, [0])
    a = np.arange(n) * 2 * np.pi / n
    st.pos[0, :n] = np.c_[reach * np.cos(a), reach * np.sin(a)]
    st.pos[0, n] = [0.0, cfg.sim.arena + 0.3]
    st.escaped[0, n] = True
    st.xg[0] = 0.0
    pd = cfg.predators
    hold = pd.count * cfg.prey.r_d / np.pi  # a ring of P holds 2 P r_d of circumference
    want = pd.r2 if clear is None else max(pd.r2, min(min(reach, school_radius(
        n, cfg.prey.r)) + clear, hold))
    assert tight_radius(cfg, st, 0) == pytest.approx(want)
    assert (tight_radius(cfg, st, 0) > pd.r2) == (n == 60 and reach >= 3.0 and bool(clear))


def test_food_time_counts_the_prey_in_play_at_the_food():
    # prey 0 and 1 at the food, prey 2 escaped (at no food while out), prey 3 far off:
    # two prey-seconds a second, over three steps; two at the food at the end
    cfg = load_config("paper", overrides=["prey.count=4", "predators.count=2"])
    _, st = init(cfg, [0])
    food = st.food[0]
    st.pos[0, :4] = [food, food + [0.5, 0.0], food, food + [6.0, 0.0]]
    st.escaped[0, 2] = True
    mon = Monitor(cfg, st)
    for _ in range(3):
        new = _step(st, cfg)
        mon.update(st, new)
        st = new
    assert mon.food_time[0] == pytest.approx(2 * 3 * cfg.sim.dt)
    out = summary(cfg, st, mon, 0, 0)
    assert (out["at_food"], out["food_time"]) == (2, pytest.approx(6 * cfg.sim.dt))


def _step(st, cfg, **fields):
    # the state one step on from st, with the given fields replaced for episode 0
    new = st.copy()
    new.t[0] = st.t[0] + cfg.sim.dt
    for k, v in fields.items():
        getattr(new, k)[0] = v
    return new


def test_pod_phase_names_attack_chase_ring():
    from baitball.metrics import ATTACK, CHASE, RING, pod_phase
    from baitball.models.predators import RETURN, S2
    mode = np.array([[S3, S0, S1], [S0, S1, S1], [S1, S2, S1], [S1, RETURN, S1]])
    assert pod_phase(mode).tolist() == [ATTACK, CHASE, RING, 0]


def test_hunt_counts_the_cycle_only_in_order():
    cfg = load_config("paper", overrides=["prey.count=3", "predators.count=3"])
    _, st = init(cfg, [0])
    mon = Monitor(cfg, st)
    # ring, attack, ring (no chase between: not a beat), chase, ring, attack
    for mode in ([S1] * 3, [S3, S1, S1], [S1] * 3, [S0, S0, S1], [S1] * 3, [S1, S3, S1]):
        new = _step(st, cfg, mode=mode)
        mon.update(st, new)
        st = new
    assert mon.hunt.cycle[0] == 4


def test_hunt_counts_traps_and_their_returns():
    cfg = load_config("paper", overrides=["prey.count=3", "predators.count=3"])
    _, st = init(cfg, [0])
    mon = Monitor(cfg, st)
    # predator 0 traps prey 1, which comes back (a return); then prey 2, killed (none)
    steps = ((dict(mode=[S2, S1, S1], trap=[1, -1, -1])),
             (dict(mode=[S1, S1, S1], trap=[-1, -1, -1])),
             (dict(mode=[S2, S1, S1], trap=[2, -1, -1])),
             (dict(mode=[S2, S1, S1], trap=[2, -1, -1])),
             (dict(mode=[S1, S1, S1], trap=[-1, -1, -1], alive=[True, True, False])))
    for fields in steps:
        new = _step(st, cfg, **fields)
        mon.update(st, new)
        st = new
    beats = summary(cfg, st, mon, 0, 0)["story"]
    assert (beats["traps"], beats["trap_returns"]) == (2, 1)


def test_hunt_times_the_ring_and_the_school_at_the_food():
    cfg = load_config("paper", overrides=["prey.count=2", "predators.count=3"])
    _, st = init(cfg, [0])
    mon = Monitor(cfg, st)
    food = st.food[0].copy()
    school = food + [[-5.0, 0.0], [-5.0, 0.2]]  # 5 m off the food
    ring = np.array([[np.cos(a), np.sin(a)] for a in np.radians([0, 120, 240])]) * 3.0
    # step 1: an uneven ring (gap 240 deg > 1.5 x 120) is no ring
    new = _step(st, cfg, mode=[S1] * 3, pos=np.r_[school, school.mean(0) + ring[[0, 0, 1]]
                                                 + [[0, 0.1], [0, -0.1], [0, 0]]])
    mon.update(st, new)
    assert np.isnan(mon.hunt.t_ring[0])
    # step 2: an even ring about the school's centre, the school still away
    st, new = new, _step(new, cfg, pos=np.r_[school, school.mean(0) + ring])
    mon.update(st, new)
    assert mon.hunt.t_ring[0] == pytest.approx(2 * cfg.sim.dt)
    # step 3: the school's centre at the food (within food_tol)
    st, new = new, _step(new, cfg, pos=np.r_[food + [[0.5, 0.0], [0.7, 0.0]], food + ring])
    mon.update(st, new)
    assert mon.hunt.t_food[0] == pytest.approx(3 * cfg.sim.dt)
    beats = summary(cfg, new, mon, 0, 0)["story"]
    assert beats["ring_before_food"] and beats["first_ring_time"] < beats["school_at_food_time"]


def test_hunt_measures_outside_escaped_clearance_and_top_speed():
    cfg = load_config("paper", overrides=["prey.count=2", "predators.count=2"])
    _, st = init(cfg, [0])
    mon = Monitor(cfg, st)
    A, dt = cfg.sim.arena, cfg.sim.dt
    pos = np.array([[0.0, 0.0], [A + 0.5, 0.0], [0.0, A + 0.3], [A + 0.2, 0.0]])
    st.pos[0] = pos - [[0.0, 0.0], [0.0, 0.0], [0.0, 0.0], [2 * dt, 0.0]]  # one moves 2 m/s
    new = _step(st, cfg, pos=pos, mode=[S1, S0], escaped=[False, True])
    mon.update(st, new)
    assert mon.hunt.outside[0] == pytest.approx(0.3)
    assert mon.hunt.near_escaped[0] == pytest.approx(0.3)  # (A + 0.2, 0) to (A + 0.5, 0)
    assert mon.hunt.speed[0, 1] == pytest.approx(2.0 / cfg.predators.v_max)
    # going home is not hunting: outside the arena then is not counted
    newer = _step(new, cfg, pos=pos + [[0, 0], [0, 0], [0, 1.0], [0, 0]],
                  mode=[RETURN, RETURN])
    mon.update(new, newer)
    assert mon.hunt.outside[0] == pytest.approx(0.3)



