"""Actions: desired velocities through the model's layers, raw unicycle inputs, checks."""

from __future__ import annotations

import math

import numpy as np
import pytest

from baitball.envs import HuntEnv, parallel_env

from envhelpers import SMALL

KW = {k.replace(".", "__"): v for k, v in SMALL.items()}


def test_point_mass_moves_exactly_with_the_commanded_velocity():
    env = parallel_env(learners=["predator_0", "prey_1"], **KW)
    env.reset(seed=0)
    dt = env.cfg.sim.dt
    i_pred, i_prey = env.core.vehicles
    p0 = env.core.st.pos[0].copy()
    env.step({"predator_0": np.array([0.3, -0.4]), "prey_1": np.array([3.0, 4.0])})
    p1 = env.core.st.pos[0]
    np.testing.assert_allclose(p1[i_pred] - p0[i_pred], dt * np.array([0.3, -0.4]), atol=1e-12)
    # longer than the command's limit v_max / u1_margin: scaled to it along the same
    # direction
    v = env.cfg.prey.v_max / env.cfg.vehicle.u1_margin * np.array([0.6, 0.8])
    np.testing.assert_allclose(p1[i_prey] - p0[i_prey], dt * v, atol=1e-12)


def test_unicycle_velocity_goes_through_the_controller():
    """In unicycle mode a velocity command is tracked, not applied: the vehicle turns."""
    env = parallel_env(learners="predator_0", **{**KW, "sim__mode": "unicycle"})
    env.reset(seed=0)
    i = env.core.vehicles[0]
    th0 = env.core.st.theta[0, i]
    back = -1.0 * np.array([math.cos(th0), math.sin(th0)])       # a U-turn
    env.step({"predator_0": back})
    th1 = env.core.st.theta[0, i]
    turn = math.remainder(th1 - th0, 2 * math.pi)
    assert 0 < abs(turn) <= env.cfg.vehicle.omega_max * env.cfg.sim.dt + 1e-12
    np.testing.assert_array_equal(env.core.st.vel_cmd[0, i], back)


@pytest.mark.parametrize("u", [(1.0, 0.5), (0.4, -2.0), (0.7, 0.0), (5.0, 9.0)])
def test_raw_unicycle_inputs_follow_the_exact_arc(u):
    env = parallel_env(learners="predator_0", action_mode="unicycle",
                       **{**KW, "sim__mode": "unicycle"})
    env.reset(seed=0)
    cfg = env.cfg
    i = env.core.vehicles[0]
    x, y = env.core.st.pos[0, i]
    th = env.core.st.theta[0, i]
    env.step({"predator_0": np.array(u)})
    # closed form: constant (u1, u2), saturated to the vehicle's limits, over dt
    u1 = min(max(u[0], 0.0), cfg.predators.v_max)
    u2 = max(min(u[1], cfg.vehicle.omega_max), -cfg.vehicle.omega_max)
    T = cfg.sim.dt
    if u2 == 0:
        xe, ye = x + u1 * T * math.cos(th), y + u1 * T * math.sin(th)
    else:
        xe = x + u1 / u2 * (math.sin(th + u2 * T) - math.sin(th))
        ye = y - u1 / u2 * (math.cos(th + u2 * T) - math.cos(th))
    np.testing.assert_allclose(env.core.st.pos[0, i], [xe, ye], atol=1e-9)
    assert math.remainder(env.core.st.theta[0, i] - (th + u2 * T), 2 * math.pi) == \
        pytest.approx(0.0, abs=1e-9)


def test_missing_action_follows_the_builtin_behaviour():
    a = parallel_env(learners="all", **KW)
    b = parallel_env(learners="all", **KW)
    _, ia = a.reset(seed=2)
    _, ib = b.reset(seed=2)
    for _ in range(15):
        _, *_, ia = a.step({})
        _, *_, ib = b.step({n: ib[n]["builtin_action"] for n in b.agents})
    np.testing.assert_array_equal(a.core.st.pos, b.core.st.pos)


def test_bad_actions_are_refused_with_the_agent_named():
    env = parallel_env(learners="predators", **KW)
    env.reset(seed=0)
    with pytest.raises(ValueError, match="action of predator_1: not finite"):
        env.step({"predator_1": np.array([np.nan, 0.0])})
    with pytest.raises(ValueError, match=r"action of predator_0: expected shape \(2,\)"):
        env.step({"predator_0": np.zeros(3)})
    with pytest.raises(ValueError, match="unknown agent 'prey_9'"):
        env.step({"prey_9": np.zeros(2)})
    g = HuntEnv(learners="predators", **KW)
    g.reset(seed=0)
    with pytest.raises(ValueError, match=r"action: expected shape \(3, 2\)"):
        g.step(np.zeros(2))


def test_raw_inputs_need_unicycle_mode():
    with pytest.raises(ValueError, match="needs sim.mode = unicycle"):
        parallel_env(action_mode="unicycle", **KW)
    with pytest.raises(ValueError, match="action_mode"):
        parallel_env(action_mode="force", **KW)
