"""One convention of observations and actions across the interfaces: a policy file flies
the same in PettingZoo, Gymnasium, the SB3/TorchRL batch and ``baitball run``."""

from __future__ import annotations

import numpy as np
import pytest

from learnhelpers import SMALL


@pytest.fixture(scope="module")
def setting():
    from baitball.envs.core import build_config
    from baitball.learning.policy import Policy

    return build_config(None, SMALL), Policy.load("hunt")


def _run_positions(cfg, policy, seed):
    """The predators' positions a step in ``baitball run`` with the policy flying them
    (with its decisions, as ``baitball run`` sets them)."""
    from baitball.learning.evaluate import pilot_for
    from baitball.recorder import simulate

    cfg = policy.configure(cfg)
    tr = simulate(cfg, [seed], pilot=pilot_for(cfg, policy))[0].trajectory
    return tr["pred_pos"], tr["prey_alive"]


@pytest.mark.slow
def test_a_policy_flies_alike_in_pettingzoo_gymnasium_and_baitball_run(setting):
    import gymnasium

    import baitball.envs  # noqa: F401
    from baitball.envs import parallel_env

    cfg, policy = setting
    seed, N = 4, cfg.prey.count
    ref, alive = _run_positions(cfg, policy, seed)
    opts = policy.env_options()
    assert opts["learners"] == "predators" and opts["action_mode"] == "residual"
    par = parallel_env(cfg, **opts)
    obs, _ = par.reset(seed=seed)
    gym = gymnasium.make("baitball/Hunt-v0", config=cfg, **opts)
    gobs, _ = gym.reset(seed=seed)
    A, D = len(par.possible_agents), policy.meta["obs_dim"]
    steps = 0
    # while prey are in play (after that a learned pod flies home in baitball run)
    while alive[steps + 1].any() and steps < 60:
        stacked = np.stack([obs[a] for a in par.possible_agents])
        # the Gymnasium team observation: each member's, led by its present flag
        np.testing.assert_array_equal(gobs.reshape(A, D + 1)[:, 1:], stacked)
        act = policy.act(stacked)
        obs, *_ = par.step(dict(zip(par.possible_agents, act)))
        gobs, *_ = gym.step(act)
        steps += 1
        for core in (par.core, gym.unwrapped.core):
            np.testing.assert_array_equal(core.st.pos[0, N:], ref[steps])
    assert steps == 60


@pytest.mark.slow
def test_the_learners_batch_shows_the_environments_observations(setting):
    # TeamBatch (under SB3 and TorchRL) and the PettingZoo environment in the task's
    # convention: the same observations and the same effect of the same actions
    from baitball.envs import parallel_env
    from baitball.learning.team import TeamBatch

    cfg, policy = setting
    team = TeamBatch("hunt", 1, config=policy.configure(cfg))
    par = parallel_env(cfg, **policy.env_options())
    o_team, (o_par, _) = team.reset(4), par.reset(seed=4)
    rng = np.random.default_rng(0)
    for _ in range(40):
        stacked = np.stack([o_par[a] for a in par.possible_agents])
        np.testing.assert_array_equal(o_team[0], stacked)
        a = rng.uniform(-1, 1, (len(par.possible_agents), 2))
        o_team = team.step(a[None]).obs
        o_par, *_ = par.step(dict(zip(par.possible_agents, a)))


def test_a_gymnasium_id_per_task():
    import gymnasium

    import baitball.envs  # noqa: F401
    from baitball.envs.rewards import RewardWeights
    from baitball.learning.tasks import TASKS

    for name, (env_id, learners) in {"hunt": ("baitball/HuntTask-v0", 6),
                                     "evade": ("baitball/EvadeTask-v0", 16),
                                     "duel": ("baitball/DuelTask-v0", 22)}.items():
        env = gymnasium.make(env_id, config=SMALL if name != "duel" else None)
        core = env.unwrapped.core
        assert core.weights == RewardWeights.from_mapping(TASKS[name].rewards)
        assert core.action_mode == TASKS[name].action
        assert env.action_space.low.min() == -1.0 and env.action_space.high.max() == 1.0
        want = {"hunt": 3, "evade": 6, "duel": learners}[name]
        assert core.n_learners == want
        _, info = env.reset(seed=0)
        # the task's own actions fly the paper's behaviour: zeros when residual
        if TASKS[name].action == "residual":
            assert not info["builtin_action"].any()
        env.close()
