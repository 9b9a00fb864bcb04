"""The SB3 VecEnv over a TeamBatch: the entries, their infos, SB3's own checks."""

from __future__ import annotations

import numpy as np
import pytest

from baitball.envs import HuntEnv
from baitball.learning.team import TeamBatch

# stable-baselines3 and torch are imported inside the tests, so collecting the suite does
# not load them

from learnhelpers import SMALL


@pytest.mark.parametrize("task, A", [("hunt", 3), ("evade", 6), ("duel", 9)])
def test_entries_are_the_team_batch_grid(task, A):
    from baitball.learning.sb3 import TeamVecEnv
    env = TeamVecEnv(task, 2, overrides=SMALL)
    ref = TeamBatch(task, 2, overrides=SMALL)
    assert env.num_envs == 2 * A
    env.seed(4)
    obs = env.reset()
    np.testing.assert_array_equal(obs, ref.reset(4).reshape(2 * A, -1))
    assert env.observation_space.contains(obs[0])
    for _ in range(130):  # beyond t_max: ends and restarts
        a = ref.builtin_action()
        env.step_async(a.reshape(2 * A, 2))
        obs, rew, done, infos = env.step_wait()
        r = ref.step(a)
        np.testing.assert_array_equal(obs, r.obs.reshape(2 * A, -1))
        np.testing.assert_array_equal(rew, r.reward.reshape(-1).astype(np.float32))
        np.testing.assert_array_equal(done, r.done.reshape(-1))
        assert [i["alive"] for i in infos] == list(r.alive.reshape(-1))
        state = ref.state()
        assert all(np.array_equal(info["state"], state[i // A]) for i, info in enumerate(infos))
        for i, info in enumerate(infos):
            b, k = divmod(i, A)
            assert ("terminal_observation" in info) == bool(r.ended[b, k])
            if r.ended[b, k]:
                np.testing.assert_array_equal(info["terminal_observation"], r.final_obs[b, k])
                assert info["episode"]["r"] == pytest.approx(r.episode_return[b, k])
                assert info["TimeLimit.truncated"] == bool(r.truncated[b, k])
            assert ("episode_stats" in info) == (b in r.finished_rows)


def test_sb3_checks_pass():
    """SB3's checker takes a Gymnasium env (the team as one agent); SB3's vector wrappers
    and PPO's own space checks take the adapter."""
    from stable_baselines3 import PPO
    from stable_baselines3.common.env_checker import check_env
    from stable_baselines3.common.vec_env import VecCheckNan, VecMonitor

    from baitball.learning.sb3 import TeamVecEnv
    check_env(HuntEnv(None, "predators", **{k.replace(".", "__"): v for k, v in SMALL.items()}))
    env = VecMonitor(VecCheckNan(TeamVecEnv("evade", 2, overrides=SMALL), raise_exception=True))
    model = PPO("MlpPolicy", env, n_steps=16, batch_size=64, n_epochs=1, seed=0)
    model.learn(600)
    assert model.num_timesteps >= 600


def test_exported_actor_is_sb3s_deterministic_action():
    from stable_baselines3 import PPO

    from baitball.learning.policy import from_sb3, policy_meta
    from baitball.learning.sb3 import TeamVecEnv
    env = TeamVecEnv("duel", 2, overrides=SMALL)
    model = PPO("MlpPolicy", env, n_steps=8, batch_size=72, n_epochs=1, seed=1)
    model.learn(300)
    pol = from_sb3(model, policy_meta("duel", "all", env.team.core.obs_spec))
    obs = np.random.default_rng(0).normal(size=(50, env.observation_space.shape[0]))
    obs = obs.astype(np.float32)
    want, _ = model.predict(obs, deterministic=True)
    np.testing.assert_allclose(pol.act(obs), want, atol=1e-6)


@pytest.mark.slow
def test_masked_entries_enter_sb3s_batch_with_a_return_of_zero():
    # what docs/learning.md says of SB3's PPO: an entry out of the game shows the zero
    # observation (which no agent in the game shows: its heading's cosine and sine are
    # never both 0), earns 0 and is done at every step, so that its return is exactly 0
    # and its advantage -V(0): it stays in PPO's batch (and its advantage normalisation)
    from stable_baselines3 import PPO

    from baitball.learning.sb3 import TeamVecEnv

    env = TeamVecEnv("evade", 2, overrides=SMALL)
    model = PPO("MlpPolicy", env, n_steps=128, batch_size=256, n_epochs=1, seed=0)
    model.learn(128 * env.num_envs)
    buf = model.rollout_buffer
    obs = buf.observations.reshape(-1, buf.observations.shape[-1])
    masked = ~obs.any(axis=1)
    live = ~masked
    assert masked.sum() > 0 and live.sum() > 0   # prey were killed within the rollout
    cos_sin = obs[live][:, 2:4]
    assert np.all(np.hypot(cos_sin[:, 0], cos_sin[:, 1]) > 0.5)
    returns, adv, values = (buf.returns.reshape(-1), buf.advantages.reshape(-1),
                            buf.values.reshape(-1))
    # an entry masked at the rollout's last step bootstraps from the next (masked) one
    last = np.zeros_like(masked.reshape(buf.returns.shape))
    last[-1] = True
    inner = masked & ~last.reshape(-1)
    np.testing.assert_array_equal(returns[inner], 0.0)
    np.testing.assert_allclose(adv[inner], -values[inner], rtol=1e-6)


def test_env_method_calls_the_shared_batch_once_for_every_entry():
    from baitball.learning.sb3 import TeamVecEnv
    env = TeamVecEnv("hunt", num_episodes=2, overrides=SMALL)
    env.reset()
    got = env.env_method("builtin_action", indices=[0, 3])
    assert len(got) == 2 and got[0] is got[1]  # one call, shared
    np.testing.assert_array_equal(got[0], env.team.builtin_action())
    assert len(env.env_method("builtin_action")) == env.num_envs
