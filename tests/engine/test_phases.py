"""The step's phases (engine/kernel.py), each alone on a hand-built state: a failure
names its phase. The states are the layout's blanks (engine/layout.py) with a few fields
set by hand; the expectations are closed forms."""

from __future__ import annotations

import math
from types import SimpleNamespace

import numpy as np
import pytest

from baitball.config import load_config
from baitball.engine import kernel, layout
from baitball.engine.params import record
from baitball.models import predators as pm
from baitball.world import arrays as world_arrays

N, P = 3, 2


def _state(**fields):
    # a blank batch of one (N prey, P predators) with fields set by hand
    a = layout.blank(layout.sizes(1, N, P, 1, N * P, layout.held_room(N, P)))
    for k, v in fields.items():
        a[k][...] = v
    return SimpleNamespace(**a)


def _setup(*overrides):
    cfg = load_config("paper", overrides=["sim.mode=point-mass", *overrides])
    return record(cfg), world_arrays(cfg)


def test_in_play_is_alive_and_in_the_arena():
    p, _ = _setup()
    home = np.array([[[4.0, 4.0], [-4.0, -4.0]]])
    pos = np.zeros((1, N + 2, 2))
    pos[0, N:] = home[0]
    old = layout.groups(_state(alive=[[True, True, False]], escaped=[[False, True, False]],
                               home=home, pos=pos))
    play = kernel.who_plays(0, p, N, P, old)
    assert play.act.tolist() == [True, False, False] and play.hunting and not play.back
    assert play.member.tolist() == [True, False, False]
    # after the hunt the network is the survivors; they fly back once the pod is home
    old = layout.groups(_state(alive=[[True, True, False]], escaped=[[True, True, False]],
                               home=home, pos=pos))
    play = kernel.who_plays(0, p, N, P, old)
    assert not play.hunting and play.member.tolist() == [True, True, False] and play.back
    pos[0, N + 1] = home[0, 1] + [p.sim_home_tol * 1.01, 0.0]
    old = layout.groups(_state(alive=[[True, True, False]], escaped=[[True, True, False]],
                               home=home, pos=pos))
    assert not kernel.who_plays(0, p, N, P, old).back


def test_the_hunt_is_over_at_t_hunt_with_prey_in_play():
    p, _ = _setup("predators.t_hunt=50")
    home = np.array([[[4.0, 4.0], [-4.0, -4.0]]])
    pos = np.zeros((1, N + 2, 2))
    pos[0, N:] = home[0]
    for t, hunting in [(49.9, True), (50.0, False)]:
        old = layout.groups(_state(alive=[[True, True, False]], escaped=[[False, True, False]],
                                   home=home, pos=pos, t=t))
        play = kernel.who_plays(0, p, N, P, old)
        assert play.act.tolist() == [True, False, False] and play.hunting == hunting
        # once it is over the network is every survivor, and the pod at home lets them back
        assert play.member.tolist() == ([True, False, False] if hunting
                                        else [True, True, False])
        assert play.back == (not hunting)


def test_point_mass_moves_by_dt_v_and_faces_its_velocity():
    p, world = _setup()
    pos = np.array([[[0.0, 0.0], [1.0, 2.0], [-3.0, 1.0], [5.0, 5.0], [-5.0, -5.0]]])
    v = np.array([[[1.0, 0.0], [0.0, -0.5], [0.0, 0.0], [0.3, 0.4], [-1.0, 1.0]]])
    old, new = layout.groups(_state(pos=pos, theta=0.7)), layout.groups(_state())
    reach = kernel.Reach(np.zeros(P + 1, dtype=np.int64), np.zeros(1, dtype=np.int64),
                         np.full(1, np.inf))
    cmd = kernel.Commands(v, np.zeros((1, 1), dtype=bool), np.zeros((1, 1, 2)), False)
    watch = kernel.brake_watch(0, p, N, P, False, old, old, np.ones(N + P, np.bool_),
                               p.sim_dt)
    assert watch.ptr[-1] == 0                                  # nobody near anybody
    kernel.move_point_mass(0, p, world, N, P, old, new, cmd, reach, watch)
    np.testing.assert_allclose(new.vehicles.pos, pos + p.sim_dt * v, rtol=0, atol=1e-15)
    want = [math.atan2(vy, vx) if math.hypot(vx, vy) > p.sim_v_eps else 0.7
            for vx, vy in v[0]]
    np.testing.assert_allclose(new.vehicles.theta[0], want)
    np.testing.assert_array_equal(new.vehicles.ref[0, :, :2], new.vehicles.pos[0])


def _watched(watch):
    return [watch.idx[watch.ptr[i]:watch.ptr[i + 1]].tolist() for i in range(N + P)]


@pytest.mark.parametrize("use_cells", [False, True])
def test_the_brake_watches_prey_pairs_and_predators_with_the_escaped(use_cells):
    p, _ = _setup()
    pos = np.array([[[0.0, 0.0], [0.3, 0.0], [5.0, 5.0], [5.2, 5.0], [5.6, 5.0]]])
    alive, movable = [[True, True, True]], np.ones(N + P, np.bool_)
    # the brake's reach for a predator: its clearance, t_brake at v_max, one step of both
    rq = p.predators_clearance + p.vehicle_t_brake * p.predators_v_max \
        + p.sim_dt * (p.prey_v_max + p.predators_v_max)
    assert 0.6 <= rq
    old = layout.groups(_state(pos=pos, alive=alive, escaped=[[False, False, True]]))
    watch = kernel.brake_watch(0, p, N, P, use_cells, old, old, movable, p.sim_dt)
    assert _watched(watch) == [[1], [0], [], [4, 2], [3, 2]]
    assert watch.walled.tolist() == [False] * N + [True] * P
    # going home, a predator brakes for the living prey only, and not for the edges
    home = layout.groups(_state(mode=[[pm.RETURN, pm.S1]]))
    watch = kernel.brake_watch(0, p, N, P, use_cells, old, home, movable, p.sim_dt)
    assert _watched(watch) == [[1], [0], [], [2], [3, 2]]
    assert watch.walled.tolist() == [False] * N + [False, True]
    # a prey in play is not braked for (a kill is a contact); a dead prey is no one
    old = layout.groups(_state(pos=pos, alive=alive, escaped=[[False, False, False]]))
    watch = kernel.brake_watch(0, p, N, P, use_cells, old, old, movable, p.sim_dt)
    assert _watched(watch) == [[1], [0], [], [4], [3]]
    # but going home it is: the hunt is over, the prey in play are survivors
    watch = kernel.brake_watch(0, p, N, P, use_cells, old, home, movable, p.sim_dt)
    assert _watched(watch) == [[1], [0], [], [2], [3]]
    movable[1] = False
    old = layout.groups(_state(pos=pos, alive=[[True, False, True]],
                               escaped=[[False, False, True]]))
    watch = kernel.brake_watch(0, p, N, P, use_cells, old, old, movable, p.sim_dt)
    assert _watched(watch) == [[], [], [], [4, 2], [3, 2]]


def test_two_point_masses_head_on_stop_at_their_clearance():
    # two prey 0.3 m apart flying at each other at 1 m/s: each is held to (d - c) / t_b
    # with t_b = max(t_brake, 2 dt) = 0.2 s, so each covers 0.075 m and they stop at
    # the clearance 0.15 m; the predators, far off and apart, fly on
    p, world = _setup()
    assert p.prey_clearance == 0.15 and max(p.vehicle_t_brake, 2 * p.sim_dt) == 0.2
    pos = np.array([[[0.0, 0.0], [0.3, 0.0], [-5.0, 1.0], [5.0, 5.0], [-5.0, -5.0]]])
    v = np.array([[[1.0, 0.0], [-1.0, 0.0], [0.0, 0.0], [0.3, 0.4], [-1.0, 1.0]]])
    old, new = layout.groups(_state(pos=pos)), layout.groups(_state())
    reach = kernel.Reach(np.zeros(P + 1, dtype=np.int64), np.zeros(1, dtype=np.int64),
                         np.full(1, np.inf))
    cmd = kernel.Commands(v, np.zeros((1, 1), dtype=bool), np.zeros((1, 1, 2)), False)
    movable = np.ones(N + P, np.bool_)
    watch = kernel.brake_watch(0, p, N, P, False, old, old, movable, p.sim_dt)
    kernel.move_point_mass(0, p, world, N, P, old, new, cmd, reach, watch)
    x = new.vehicles.pos[0]
    np.testing.assert_allclose(x[:2], [[0.075, 0.0], [0.225, 0.0]], rtol=0, atol=1e-12)
    np.testing.assert_allclose(x[3:], pos[0, 3:] + p.sim_dt * v[0, 3:], rtol=0, atol=1e-15)


def test_kills_go_to_the_nearest_predator_within_r_kill_and_only_prey_in_play():
    p, world = _setup()
    r = p.prey_r_kill
    pos = np.array([[[0.0, 0.0], [10.0, 0.0], [0.0, 10.0], [0.5 * r, 0.0], [0.2 * r, 0.0]]])
    old = layout.groups(_state(pos=pos))
    new = layout.groups(_state(pos=pos))
    # both predators near prey 0 (the second nearer), predator 0 near nobody else
    reach = kernel.Reach(np.array([0, 1, 2]), np.array([0, 0]), np.array([0.5 * r, 0.2 * r]))
    active = np.array([True, True, True])
    kernel.kills(0, p, world, N, P, old, new, reach, active)
    assert new.school.alive[0].tolist() == [False, True, True]
    assert new.school.killer[0, 0] == 1 and new.pod.kills[0].tolist() == [0, 1]
    assert new.school.kill_time[0, 0] == pytest.approx(p.sim_dt)
    # a prey not in play is not killed
    new = layout.groups(_state(pos=pos))
    kernel.kills(0, p, world, N, P, old, new, reach, np.array([False, True, True]))
    assert new.school.alive[0].all() and new.pod.kills[0].sum() == 0


def test_events_mark_escapes_and_resolve_once_nobody_is_in_play():
    p, world = _setup()
    a = p.sim_arena
    home = np.array([[[5.0, 5.0], [-5.0, -5.0]]])
    pos = np.array([[[a + 0.1, 0.0], [0.0, 0.0], [1.0, 1.0], [5.0, 5.0], [-5.0, -5.0]]])
    old = layout.groups(_state(home=home, pos=pos, alive=[[True, False, False]]))
    new = layout.groups(_state(pos=pos, alive=[[True, False, False]], food=[[0.0, 0.0]]))
    kernel.episode_events(0, p, N, P, old, new)
    assert new.school.escaped[0].tolist() == [True, False, False]
    assert new.school.escape_time[0, 0] == pytest.approx(p.sim_dt)
    # the survivor is outside, not at the food: not resolved yet
    assert new.clock.end_reason[0] == 0 and not new.clock.done[0]
    new = layout.groups(_state(pos=pos, alive=[[False, False, False]]))
    kernel.episode_events(0, p, N, P, old, new)  # everyone dead, predators home
    assert new.clock.end_reason[0] == 1 and new.clock.done[0]
    assert new.clock.steps[0] == 1 and new.clock.t[0] == pytest.approx(p.sim_dt)


def test_a_plugin_pod_chases_while_it_sees_prey_and_else_returns():
    old = layout.groups(_state(mode=[[pm.S1, pm.S0]], t=4.0, t_entered=1.0, c2=-1.0,
                               trap=[[2, 1]], rr=3, attacks=3))
    new = layout.groups(_state())
    seen = kernel.Sightings(np.array([0, 1, 1]), np.zeros(1, dtype=np.int64), *[np.zeros(1)] * 4)
    on = kernel.Play(np.ones(N, np.bool_), np.ones(N, np.bool_), True, False)
    kernel.plugin_machine(0, P, old, new, on, seen)
    assert new.pod.mode[0].tolist() == [pm.S0, pm.S0]
    assert new.pod.t_entered[0].tolist() == [4.0, 1.0]  # only the one that changed state
    assert new.pod.trap[0].tolist() == [-1, -1] and new.pod.c2[0].tolist() == [-1.0, -1.0]
    assert new.pod.rr[0] == 3 and new.pod.attacks[0] == 3
    # the hunt over (predators.t_hunt): home, whatever it sees
    over = kernel.Play(np.ones(N, np.bool_), np.ones(N, np.bool_), False, False)
    kernel.plugin_machine(0, P, old, new, over, seen)
    assert new.pod.mode[0].tolist() == [pm.RETURN, pm.RETURN]
    seen = kernel.Sightings(np.zeros(P + 1, dtype=np.int64), *[np.zeros(1)] * 5)
    kernel.plugin_machine(0, P, old, new, on, seen)
    assert new.pod.mode[0].tolist() == [pm.RETURN, pm.RETURN]


def test_the_pod_graph_lists_every_pair_at_its_distance():
    p, world = _setup()
    pos = np.array([[[0.0, 0.0]] * N + [[0.0, 0.0], [3.0, 4.0]]])
    g = kernel.pod_graph(0, p, world, N, P, layout.groups(_state(pos=pos)))
    assert g.pptr.tolist() == [0, 2, 4] and g.pidx.tolist() == [0, 1, 0, 1]
    np.testing.assert_allclose(g.pdist, [0.0, 5.0, 5.0, 0.0])
    # the ATC weights of each predator sum to one
    np.testing.assert_allclose(g.ap.reshape(P, P).sum(axis=0), 1.0)


def test_commands_are_held_to_v_max_over_the_margin():
    p, _ = _setup()
    v = np.array([[[3.0, 4.0], [0.3, 0.4], [0.0, 0.0], [-6.0, 8.0], [0.1, 0.0]]])
    new = layout.groups(_state(vel_cmd=v))
    kernel.command_limits(0, p, N, P, new)
    cap = np.r_[[p.prey_v_max] * N, [p.predators_v_max] * P] / p.vehicle_u1_margin
    n = np.hypot(*v[0].T)
    want = v[0] * np.minimum(1.0, cap / np.where(n > 0, n, 1.0))[:, None]
    np.testing.assert_allclose(new.vehicles.vel_cmd[0], want, rtol=1e-15, atol=0)
    assert np.hypot(*new.vehicles.vel_cmd[0].T)[[0, 3]] == pytest.approx(cap[[0, 3]])


def test_the_static_food_stays_put():
    p, world = _setup()
    old, new = layout.groups(_state(food=[[6.0, 6.0]])), layout.groups(_state())
    noise = kernel.draws(p, N, P, kernel.Lists(np.zeros(N + 1, dtype=np.int64),
                                                np.zeros(0, dtype=np.int64), np.zeros(0),
                                                np.zeros(P + 1, dtype=np.int64),
                                                np.zeros(0, dtype=np.int64),
                                                np.zeros(0, dtype=np.int8), 0), np.zeros(1))
    kernel.food_motion(0, p, world, old, new, noise)
    assert new.food.food[0].tolist() == [6.0, 6.0]


def test_the_noise_layout_gives_each_use_its_own_normals():
    p, _ = _setup()
    sflag = np.array([1, 2, 3, 1], dtype=np.int8)  # 3 sightings, 2 detections
    lists = kernel.Lists(np.zeros(N + 1, dtype=np.int64), np.zeros(0, dtype=np.int64),
                         np.zeros(0), np.array([0, 2, 4]), np.array([0, 1, 2, 0]), sflag, 2)
    d = kernel.draws(p, N, P, lists, np.zeros(1))
    # food 2N, distance P, direction 2P, coin P, then 2 per detection and per sighting
    assert (d.food, d.dist, d.unit, d.tie) == (0, 2 * N, 2 * N + P, 2 * N + 3 * P)
    assert d.threat == 2 * N + 4 * P and d.sight == d.threat + 4 and d.walk == d.sight + 6
    assert d.size == d.walk and d.buf.shape[0] >= d.size  # no links, no random walk


@pytest.mark.parametrize("clearance", [0.15, 0.0])
def test_two_unicycles_head_on_keep_their_clearance(clearance):
    # two prey 1 m apart, facing each other, commanded at each other: braked, the
    # closest they come is the clearance; without the brake they fly into each other
    p, world = _setup("sim.mode=unicycle", f"prey.clearance={clearance}")
    pose = np.array([[0.0, 0.0, 0.0], [1.0, 0.0, math.pi], [-5.0, 1.0, 0.0],
                     [5.0, 5.0, 0.0], [-5.0, -5.0, 0.0]])
    v = np.zeros((1, N + P, 2))
    v[0, 0, 0], v[0, 1, 0] = 0.8, -0.8
    cmd = kernel.Commands(v, np.zeros((1, 1), dtype=bool), np.zeros((1, 1, 2)), False)
    reach = kernel.Reach(np.zeros(P + 1, dtype=np.int64), np.zeros(1, dtype=np.int64),
                         np.full(1, np.inf))
    ref = np.zeros((1, N + P, 4))
    ref[0, :, :3] = pose
    old = layout.groups(_state(pos=pose[None, :, :2], theta=pose[None, :, 2], ref=ref))
    movable, closest = np.ones(N + P, np.bool_), np.inf
    h = p.sim_dt / kernel.dynamics.substeps(p.sim_dt, p.vehicle_h)
    for _ in range(20):
        new = layout.groups(_state())
        watch = kernel.brake_watch(0, p, N, P, False, old, old, movable, h)
        kernel.move_unicycles(0, p, world, N, P, old, new, cmd, reach, movable, watch)
        closest = min(closest, math.dist(new.vehicles.pos[0, 0], new.vehicles.pos[0, 1]))
        old = new
    if clearance:
        assert clearance - 1e-9 <= closest < clearance + 0.05
    else:
        assert closest < 0.05


def test_the_school_evades_during_the_hunt_and_forages_clear_of_the_pod_after_it():
    # prey 0 at the origin with the food estimated east; predator 0 at (0, 0.5), heard:
    # while the hunt is on it evades (prey.evade); once it is over it forages
    # (prey.forage) with the predators' clearance added to its push (gamma_sep s)
    from baitball.models import prey as pr
    from baitball.models.spacing import clearance
    p, world = _setup()
    pos = np.array([[[0.0, 0.0], [-6.0, 5.0], [6.0, -5.0], [0.0, 0.5], [8.0, 8.0]]])
    old = layout.groups(_state(pos=pos, alive=True))
    new = layout.groups(_state(w=[[[5.0, 0.0]] * N]))
    lone = np.arange(N + 1, dtype=np.int64)                 # each prey alone with itself
    lists = kernel.Lists(lone, np.arange(N, dtype=np.int64), np.zeros(N), lone,
                         np.arange(N, dtype=np.int64), np.zeros(N, np.bool_), 0)
    threats = kernel.Threats(np.array([0, 1, 1, 1]), np.array([0]), np.array([[0.0, 0.5]]))
    noise = kernel.Draws(np.zeros(8), *[0] * 10, 8)
    vel = np.zeros((N + P, 2))
    for hunting in (True, False):
        play = kernel.Play(np.ones(N, np.bool_), np.ones(N, np.bool_), hunting, False)
        kernel.school_behaviour(0, p, world, N, old, new, lists, play, threats, noise)
        if hunting:
            want = pr.evade(0.0, 0.0, threats.txy, threats.tp, 0, 1, vel[N:], 0.0, 0.0,
                            p.prey_lambda_e, p.prey_eta, p.prey_v_max)
        else:
            cx, cy = clearance(0.0, 0.0, pos[0, N:], p.prey_r)
            assert cy < 0 and cx == 0                           # away from the predator
            want = pr.forage(0.0, 0.0, 5.0, 0.0, 0.0, 0.0, p.prey_gamma_sep * cx,
                             p.prey_gamma_sep * cy, p.prey_lambda_, p.prey_beta,
                             p.prey_v_max)
        np.testing.assert_allclose(new.vehicles.vel_cmd[0, 0], want, atol=1e-15)
