"""The engine: batching, determinism, accounting invariants, kills and escapes."""

import numpy as np
import pytest

from baitball.config import load_config
from baitball.engine import Actions, init, step
from baitball.geometry import norm
from baitball.recorder import simulate
from baitball.engine.state import RESOLVED
from baitball.models.predators import RETURN


def short(mode, *extra):
    return load_config("paper", overrides=[f"sim.mode={mode}", "sim.t_max=25", *extra])


@pytest.mark.parametrize("mode", ["point-mass", "unicycle"])
def test_batch_equals_singles_bit_for_bit(mode):
    cfg = short(mode)
    seeds = [5, 0, 11]
    batch = simulate(cfg, seeds)
    for run in batch:
        single = simulate(cfg, run.seed)[0]
        assert single.summary == run.summary
        for k, a in single.trajectory.items():
            assert np.array_equal(a, run.trajectory[k], equal_nan=True), k


def test_same_seed_same_run_other_seed_other_run():
    cfg = short("point-mass")
    a, b, c = (simulate(cfg, s)[0] for s in (3, 3, 4))
    assert all(np.array_equal(a.trajectory[k], b.trajectory[k], equal_nan=True)
               for k in a.trajectory)
    assert not np.array_equal(a.trajectory["prey_pos"][:50], c.trajectory["prey_pos"][:50])


def test_no_global_random_state_is_touched():
    np.random.seed(123)
    before = np.random.get_state()[1].copy()
    simulate(short("point-mass", "sim.t_max=2"), 0)
    assert np.array_equal(before, np.random.get_state()[1])


@pytest.mark.parametrize("mode", ["point-mass", "unicycle"])
def test_accounting_invariants_every_step(mode):
    cfg = load_config("paper", overrides=[f"sim.mode={mode}"])
    N = cfg.prey.count
    eng, st = init(cfg, [0, 1, 2])
    v_max = np.r_[[cfg.prey.v_max] * N, [cfg.predators.v_max] * cfg.predators.count]
    while not st.done.all():
        new = step(eng, st)
        killed, escaped = ~new.alive, new.escaped
        active = new.alive & ~new.escaped
        assert ((killed.sum(1) + escaped.sum(1) + active.sum(1)) == N).all()
        assert not (killed & escaped).any()
        assert (killed >= ~st.alive).all() and (escaped >= st.escaped).all()
        assert np.array_equal(np.isfinite(new.kill_time), killed)
        assert np.array_equal(np.isfinite(new.escape_time), escaped)
        # the vehicles never fly faster than v_max; the commands leave the headroom
        assert (norm(new.vel) <= v_max + 1e-9).all()
        assert (norm(new.vel_cmd) <= v_max / cfg.vehicle.u1_margin + 1e-12).all()
        assert ((new.mode >= 0) & (new.mode <= 4)).all()
        for a in (new.pos, new.theta, new.vel, new.w, new.xg, new.wp):
            assert np.isfinite(a).all()
        st = new
    assert (st.end_reason == RESOLVED).all()


def _one_on_one(dt=0.5):
    cfg = load_config("paper", overrides=["sim.mode=point-mass", f"sim.dt={dt}",
                                          "prey.count=1", "predators.count=1",
                                          "prey.start.jitter=0", "predators.start.jitter=0",
                                          "prey.start.center=[0,0]",
                                          "predators.start.center=[-0.35,0.1]",
                                          "vehicle.u1_margin=1"])  # commands at v_max
    return cfg, *init(cfg, [0])


def test_a_fast_pass_cannot_jump_over_a_prey():
    cfg, eng, st = _one_on_one()
    # both end points of the step are farther than r_kill, the segment passes at 0.1
    v = np.zeros((1, 2, 2))
    v[0, 1] = [cfg.predators.v_max, 0.0]
    act = Actions(mask=np.ones((1, 2), bool), velocity=v)
    new = step(eng, st, act)
    p1 = new.pos[0, 1]
    assert norm(p1 - np.zeros(2)) > cfg.prey.r_kill
    assert norm(st.pos[0, 1]) > cfg.prey.r_kill
    assert not new.alive[0, 0] and new.killer[0, 0] == 0
    assert new.kill_time[0, 0] == pytest.approx(cfg.sim.dt)
    assert new.kills[0, 0] == 1


def test_escape_and_hover_in_the_band():
    cfg = load_config("paper", overrides=["sim.mode=point-mass", "prey.count=1",
                                          "prey.start.center=[9.95,0]", "prey.start.jitter=0"])
    eng, st = init(cfg, [0])
    v = np.zeros((1, 1 + cfg.predators.count, 2))
    v[0, 0] = [1.0, 0.0]
    mask = np.zeros((1, 1 + cfg.predators.count), bool)
    mask[0, 0] = True
    st = step(eng, st, Actions(mask, velocity=v))
    assert st.escaped[0, 0] and st.alive[0, 0] and st.escape_time[0, 0] == pytest.approx(0.1)
    # then it is out of the hunt: predators go home, it flies back to the food, episode ends
    while not st.done.all():
        st = step(eng, st)
    assert st.end_reason[0] == RESOLVED
    assert norm(st.prey_pos[0, 0] - np.array(cfg.food.position)) <= cfg.sim.food_tol
    assert (norm(st.pred_pos[0] - st.home[0]) <= cfg.sim.home_tol).all()


def test_a_hunt_ends_after_t_hunt_with_prey_in_play():
    # a pod of one against the paper's school cannot kill them all in 20 s: at t_hunt it
    # goes home, the prey still in play are survivors, and the run resolves once the pod
    # is home and every survivor at the food
    cfg = load_config("paper", overrides=["sim.mode=point-mass", "predators.count=1",
                                          "predators.t_hunt=20"])
    eng, st = init(cfg, [0])
    modes = []
    while not st.done.all():
        st = step(eng, st)
        modes.append((float(st.t[0]), int(st.mode[0, 0])))
    assert st.end_reason[0] == RESOLVED
    in_play = st.alive[0] & ~st.escaped[0]
    assert in_play.any(), "the pod should leave prey in play"
    assert float(st.t[0]) > 20.0
    # every predator state after t_hunt is RETURN, and one before it is not
    assert all(m == RETURN for t, m in modes if t > 20.0 + 1e-9)
    assert any(m != RETURN for t, m in modes if t <= 20.0)
    assert (norm(st.pred_pos[0] - st.home[0]) <= cfg.sim.home_tol).all()
    n = st.alive[0].sum()  # the survivors' reach, R(n) + r/2 (docs/model.md §4.7)
    reach = max(cfg.sim.food_tol, cfg.prey.r * np.sqrt(n * np.sqrt(3) / (2 * np.pi))
                + 0.5 * cfg.prey.r)
    assert (norm(st.prey_pos[0][st.alive[0]] - np.array(cfg.food.position)) <= reach).all()


def test_point_mass_moves_exactly_with_the_command():
    cfg, eng, st = _one_on_one(dt=0.1)
    v = np.array([[[0.3, -0.4], [0.0, 1.0]]])
    new = step(eng, st, Actions(np.ones((1, 2), bool), velocity=v))
    np.testing.assert_allclose(new.pos[0], st.pos[0] + 0.1 * v[0], rtol=0, atol=1e-15)


def test_raw_inputs_follow_the_unicycle_arc():
    cfg = load_config("paper", overrides=["prey.count=1", "predators.count=1",
                                          "vehicle.h=0.0142857"])
    eng, st = init(cfg, [0])
    u = np.array([[[0.8, 1.0], [1.2, -0.5]]])
    new = step(eng, st, Actions(np.ones((1, 2), bool), inputs=u))
    T = cfg.sim.dt
    for m in range(2):
        u1, u2 = u[0, m]
        th0 = st.theta[0, m]
        expect = st.pos[0, m] + (u1 / u2) * np.array([np.sin(th0 + u2 * T) - np.sin(th0),
                                                      np.cos(th0) - np.cos(th0 + u2 * T)])
        np.testing.assert_allclose(new.pos[0, m], expect, atol=1e-12)
