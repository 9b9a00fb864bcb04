"""Seeding as Gymnasium defines it, and multi-step determinism."""

from __future__ import annotations

import random

import numpy as np
import pytest

from baitball.envs import HuntEnv, HuntVectorEnv, parallel_env
from baitball.recorder import simulate

from envhelpers import SMALL, small_config

KW = {k.replace(".", "__"): v for k, v in {**SMALL, "sim.t_max": 60.0}.items()}


def _random_rollout(env, seed, steps, action_seed=0):
    """Observations, rewards, flags and states of ``steps`` steps of random actions."""
    obs, infos = env.reset(seed=seed)
    for i, a in enumerate(env.possible_agents):
        env.action_space(a).seed(action_seed + i)
    record = [(obs, infos)]
    for _ in range(steps):
        if not env.agents:
            break
        actions = {a: env.action_space(a).sample() for a in env.agents}
        out = env.step(actions)
        record.append(out + (env.state(),))
    return record


def _assert_records_equal(r1, r2):
    assert len(r1) == len(r2)
    for x, y in zip(r1, r2):
        for a, b in zip(x, y):
            if isinstance(a, dict):
                assert a.keys() == b.keys()
                for k in a:
                    if isinstance(a[k], dict):
                        assert a[k].keys() == b[k].keys()
                        for kk in a[k]:
                            np.testing.assert_array_equal(a[k][kk], b[k][kk])
                    else:
                        np.testing.assert_array_equal(a[k], b[k])
            else:
                np.testing.assert_array_equal(a, b)


def test_two_envs_same_seed_200_steps_identical():
    make = lambda: parallel_env(learners="all", **KW)
    r1 = _random_rollout(make(), seed=31, steps=200)
    r2 = _random_rollout(make(), seed=31, steps=200)
    assert len(r1) == 201                      # 200 steps played, nobody ran out
    _assert_records_equal(r1, r2)
    r3 = _random_rollout(make(), seed=32, steps=5)
    assert not np.array_equal(r1[0][0]["prey_0"], r3[0][0]["prey_0"])


def test_reset_seed_reproduces_episode_on_the_same_env():
    env = parallel_env(learners="all", **KW)
    r1 = _random_rollout(env, seed=9, steps=60)
    r2 = _random_rollout(env, seed=9, steps=60)
    _assert_records_equal(r1, r2)


def test_unseeded_reset_continues_a_deterministic_sequence():
    a, b = parallel_env(**KW), parallel_env(**KW)
    a.reset(seed=5)
    for _ in range(7):                      # playing does not disturb the sequence
        a.step({})
    b.reset(seed=5)
    seq_a = [a.reset()[1]["predator_0"]["episode_seed"] for _ in range(3)]
    seq_b = [b.reset()[1]["predator_0"]["episode_seed"] for _ in range(3)]
    assert seq_a == seq_b and len(set(seq_a)) == 3 and 5 not in seq_a


def test_reset_seed_is_the_run_seed():
    """``reset(seed=S)`` starts the episode of ``simulate(cfg, S)`` (= ``baitball run --seed S``)."""
    cfg = small_config()
    env = parallel_env(cfg)
    env.reset(seed=123)
    tr = simulate(cfg.model_copy(update={"sim": cfg.sim.model_copy(update={"t_max": 0.1})}),
                  123)[0].trajectory
    np.testing.assert_array_equal(env.core.st.pos[0, :6], tr["prey_pos"][0])
    np.testing.assert_array_equal(env.core.st.pos[0, 6:], tr["pred_pos"][0])
    # an unseeded episode draws its engine seed from the env's generator
    _, infos = env.reset()
    s = infos["predator_0"]["episode_seed"]
    env2 = parallel_env(cfg)
    env2.reset(seed=s)
    np.testing.assert_array_equal(env2.core.st.pos, env.core.st.pos)


def test_gym_env_seeding():
    cfg = small_config()
    env = HuntEnv(cfg)
    o1, i1 = env.reset(seed=77)
    o2, _ = env.reset()
    o3, _ = env.reset(seed=77)
    o4, _ = env.reset()
    np.testing.assert_array_equal(o1, o3)
    np.testing.assert_array_equal(o2, o4)
    assert not np.array_equal(o1, o2)
    assert i1["episode_seed"] == 77


def test_no_global_random_state_touched():
    np_state = np.random.get_state()
    py_state = random.getstate()
    env = parallel_env(learners="all", **KW)
    _random_rollout(env, seed=3, steps=20)
    env.reset()
    envs = HuntVectorEnv(2, small_config())
    _, info = envs.reset()
    envs.step(info["builtin_action"])
    after = np.random.get_state()
    assert np_state[0] == after[0] and np.array_equal(np_state[1], after[1])
    assert np_state[2:] == after[2:]
    assert random.getstate() == py_state


@pytest.mark.parametrize("bad", [-1, 1.5, "3", True])
def test_bad_seed_is_refused(bad):
    env = parallel_env(**KW)
    with pytest.raises(ValueError, match="seed"):
        env.reset(seed=bad)
