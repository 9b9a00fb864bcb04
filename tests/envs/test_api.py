"""The contract kits of PettingZoo and Gymnasium, and the spaces, infos and render."""

from __future__ import annotations

import warnings

import gymnasium
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env
from pettingzoo.test import parallel_api_test, parallel_seed_test

from baitball.envs import HuntEnv, HuntVectorEnv, parallel_env

from envhelpers import SMALL, small_config

KW = {k.replace(".", "__"): v for k, v in SMALL.items()}


@pytest.mark.parametrize("learners", ["predators", "prey", "all"])
def test_parallel_api(learners):
    parallel_api_test(parallel_env(learners=learners, **KW), num_cycles=200)


@pytest.mark.parametrize("learners", ["all", ["prey_1", "predator_2"]])
def test_parallel_seed(learners):
    parallel_seed_test(lambda: parallel_env(learners=learners, **KW))


def test_parallel_api_unicycle_raw_inputs():
    env = parallel_env(learners="all", action_mode="unicycle",
                       **{**KW, "sim__mode": "unicycle", "sim__t_max": 3.0})
    parallel_api_test(env, num_cycles=40)


@pytest.mark.parametrize("learners", ["predators", "prey_3"])
def test_gymnasium_check_env(learners):
    env = gymnasium.make("baitball/Hunt-v0", learners=learners, **KW)
    check_env(env.unwrapped)
    env.close()


def test_check_env_with_render_mode():
    env = gymnasium.make("baitball/Hunt-v0", render_mode="rgb_array", **{**KW, "sim__t_max": 2.0})
    check_env(env.unwrapped)


def test_registered_spec_and_vector_entry_point():
    spec = gymnasium.spec("baitball/Hunt-v0")
    assert spec.entry_point == "baitball.envs.gym_env:HuntEnv"
    envs = gymnasium.make_vec("baitball/Hunt-v0", num_envs=3, **KW)
    assert isinstance(envs.unwrapped, HuntVectorEnv)
    assert envs.metadata["autoreset_mode"] == gymnasium.vector.AutoresetMode.NEXT_STEP
    obs, infos = envs.reset(seed=1)
    assert obs.shape == envs.observation_space.shape == (3,) + envs.single_observation_space.shape
    assert obs in envs.observation_space
    envs.action_space.seed(0)
    obs, rew, term, trunc, infos = envs.step(envs.action_space.sample())
    assert rew.shape == term.shape == trunc.shape == (3,) and rew.dtype == np.float64
    assert obs in envs.observation_space
    assert infos["builtin_action"].shape == (3,) + envs.single_action_space.shape
    assert infos["_builtin_action"].all()
    envs.close()


def test_vector_env_matches_gym_env_rows():
    """Row b of the vector form is the Gym env reset with the same episode seed."""
    cfg = small_config()
    envs = HuntVectorEnv(2, cfg, learners="prey")
    single = [HuntEnv(cfg, learners="prey") for _ in range(2)]
    obs, infos = envs.reset(seed=[8, 3])
    outs = [e.reset(seed=s) for e, s in zip(single, (8, 3))]
    for b in range(2):
        np.testing.assert_array_equal(obs[b], outs[b][0])
    rng = np.random.default_rng(0)
    for _ in range(20):
        act = rng.uniform(-1, 1, size=envs.action_space.shape)
        obs, rew, term, trunc, _ = envs.step(act)
        for b in range(2):
            o, r, te, tr, _ = single[b].step(act[b])
            np.testing.assert_array_equal(obs[b], o)
            assert rew[b] == r and term[b] == te and trunc[b] == tr


def test_spaces_are_cached_and_per_group():
    env = parallel_env(learners="all", **KW)
    for a in env.possible_agents:
        assert env.observation_space(a) is env.observation_space(a)
        assert env.action_space(a) is env.action_space(a)
    cfg = env.cfg
    assert np.all(env.action_space("predator_0").high == cfg.predators.v_max)
    assert np.all(env.action_space("prey_0").high == cfg.prey.v_max)
    assert env.action_space("prey_0").dtype == np.float64
    raw = parallel_env(learners="all", action_mode="unicycle", **{**KW, "sim__mode": "unicycle"})
    sp = raw.action_space("predator_0")
    assert sp.low[0] == 0.0 and sp.high[0] == cfg.predators.v_max
    assert sp.high[1] == -sp.low[1] == cfg.vehicle.omega_max


def test_state_and_state_space():
    env = parallel_env(learners="predators", **KW)
    env.reset(seed=0)
    s = env.state()
    assert s.shape == env.state_space.shape == (7 * 9 + 1,)
    assert s in env.state_space
    st = env.core.st
    np.testing.assert_array_equal(s[:2], st.pos[0, 0].astype(np.float32))
    np.testing.assert_array_equal(s[7 * 6:7 * 6 + 2], st.pos[0, 6].astype(np.float32))
    for _ in range(30):
        env.step({})
        s = env.state()
        assert s in env.state_space and np.isfinite(s).all()
    in_play = s[6:7 * 6:7]
    np.testing.assert_array_equal(in_play, env.core.st.alive[0] & ~env.core.st.escaped[0])


def test_infos_carry_builtin_action_and_state():
    env = parallel_env(learners="all", **KW)
    obs, infos = env.reset(seed=0)
    v = env.core.dec.v_cmd[0]
    np.testing.assert_array_equal(infos["prey_2"]["builtin_action"], v[2])
    np.testing.assert_array_equal(infos["predator_1"]["builtin_action"], v[6 + 1])
    assert infos["predator_1"]["builtin_state"] == int(env.core.dec.memory["mode"][0, 1])
    assert "builtin_state" not in infos["prey_2"]
    assert infos["prey_2"]["episode_seed"] == 0


def test_render_rgb_array():
    env = parallel_env(learners="predators", render_mode="rgb_array", **KW)
    env.reset(seed=0)
    frame = env.render()
    assert frame.dtype == np.uint8 and frame.ndim == 3 and frame.shape[2] == 3
    assert frame.std() > 0                      # something is drawn
    envs = HuntVectorEnv(2, small_config(), render_mode="rgb_array")
    envs.reset(seed=0)
    frames = envs.render()
    assert len(frames) == 2 and frames[0].shape == frame.shape
    env.close()
    envs.close()


def test_render_without_mode_warns_and_returns_none():
    env = parallel_env(learners="predators", **KW)
    env.reset(seed=0)
    with warnings.catch_warnings(record=True) as w:
        warnings.simplefilter("always")
        assert env.render() is None
    assert w


def test_render_draws_the_obstacles():
    # a large disc at the arena's centre: its fill colour covers the frame's centre
    from baitball.viz.style import OBSTACLE_COLOR
    from matplotlib.colors import to_rgb
    cfg = {"world": {"obstacles": [{"kind": "circle", "center": [0.0, 0.0], "radius": 3.0}]}}
    frames = []
    for c in (None, cfg):
        env = parallel_env(learners="predators", render_mode="rgb_array", config=c)
        env.reset(seed=0)
        frames.append(env.render())
        env.close()
    H, W, _ = frames[0].shape
    centre = frames[1][int(0.53 * H), W // 2] / 255.0
    assert np.allclose(centre, to_rgb(OBSTACLE_COLOR), atol=0.05), centre
    assert not np.allclose(frames[0][int(0.53 * H), W // 2] / 255.0, to_rgb(OBSTACLE_COLOR),
                           atol=0.05)


@pytest.mark.parametrize("setting", [
    {"prey__strategy": "couzin", "predators__strategy": "janosov"},
    {"prey__links": {"loss": 0.5, "delay": 2}, "predators__links": {"burst": True}},
])
def test_the_environments_run_with_strategies_and_imperfect_links(setting):
    parallel_api_test(parallel_env(learners="prey", **{**KW, **setting}), num_cycles=100)
    env = gymnasium.make("baitball/Hunt-v0", **{**KW, **setting, "sim__t_max": 2.0})
    check_env(env.unwrapped, skip_render_check=True)
