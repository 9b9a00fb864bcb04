"""The TorchRL view of a TeamBatch (baitball.learning.torchrl_env) and its PPO loop."""

from __future__ import annotations

from collections import defaultdict

import numpy as np
import pytest

from baitball.envs.core import new_generator, next_episode_seed
from baitball.learning.team import TeamBatch

# torch, TensorDict and TorchRL are imported inside the tests and fixtures, so collecting
# the suite does not load them

POINT = {"sim.mode": "point-mass"}
#: a small hunt whose episodes end (every prey killed) between steps 370 and 470, each
#: at its own step, and the next ones after step 870: the collector's resets are partial
SMALL = {**POINT, "prey.count": 4, "predators.count": 2}


def builtin(env):
    """The model's own actions, a float32 tensor as the action spec holds."""
    import torch

    return torch.from_numpy(env.team.builtin_action().astype(np.float32))


@pytest.mark.parametrize("task, A", [("hunt", 6), ("evade", 16), ("duel", 22)])
def test_specs_pass_torchrl_check(task, A):
    import torch
    from torchrl.envs.utils import check_env_specs

    from baitball.learning.torchrl_env import TeamEnv

    env = TeamEnv(task, 2, overrides=POINT, groups="one")
    check_env_specs(env, seed=0)
    D = env.team.obs_dim
    assert env.batch_size == (2,) and env.n_agents == A
    assert env.full_observation_spec["agents", "observation"].shape == (2, A, D)
    assert env.full_observation_spec["agents", "mask"].dtype == torch.bool
    assert env.full_action_spec["agents", "action"].shape == (2, A, 2)
    assert env.full_reward_spec["agents", "reward"].shape == (2, A, 1)
    assert env.full_done_spec["done"].shape == (2, 1)
    assert env.reset_keys == ["_reset"] and env.action_key == ("agents", "action")
    td = env.reset()
    assert td["state"].shape == (2, env.team.state().shape[1])
    assert np.array_equal(td["agents", "observation"].numpy(), env.team.observation())


@pytest.mark.parametrize("task, groups", [("hunt", {"predators": 6}),
                                          ("evade", {"prey": 16}),
                                          ("duel", {"prey": 16, "predators": 6})])
def test_a_group_per_team(task, groups):
    # by default each team is a group of its own, and its keys hold the slices of the
    # one-group layout: the same observations, masks and rewards under the same actions
    import torch
    from torchrl.envs.utils import check_env_specs

    from baitball.learning.torchrl_env import TeamEnv

    env = TeamEnv(task, 2, overrides=POINT)
    one = TeamEnv(task, 2, overrides=POINT, groups="one")
    check_env_specs(env, seed=0)
    assert {g: len(n) for g, n in env.group_map.items()} == groups
    names = one.group_map["agents"]
    where = {g: [names.index(a) for a in env.group_map[g]] for g in groups}
    assert sorted(sum(where.values(), [])) == list(range(len(names)))
    D = env.team.obs_dim
    for g, n in groups.items():
        assert env.full_observation_spec[g, "observation"].shape == (2, n, D)
        assert env.full_action_spec[g, "action"].shape == (2, n, 2)
        assert env.full_reward_spec[g, "reward"].shape == (2, n, 1)
    env.set_seed(5)
    one.set_seed(5)
    td, td1 = env.reset(), one.reset()
    rng = np.random.default_rng(0)
    for _ in range(30):
        a = rng.uniform(-1, 1, (2, one.n_agents, 2)).astype(np.float32)
        td1 = one.step(td1.set(("agents", "action"), torch.from_numpy(a)))
        for g, idx in where.items():
            td.set((g, "action"), torch.from_numpy(a[:, idx]))
        td = env.step(td)
        for g, idx in where.items():
            for k in ("observation", "mask", "reward"):
                assert torch.equal(td["next", g, k], td1["next", "agents", k][:, idx])
        td, td1 = td["next"], td1["next"]


def test_unknown_grouping_is_refused():
    from baitball.learning.torchrl_env import TeamEnv

    with pytest.raises(ValueError, match="groups: 'each' is not one of team, one"):
        TeamEnv("hunt", 2, overrides=SMALL, groups="each")


def _rollout(task, B, seed, steps):
    """The env stepped by the built-in actions as a collector steps it (reset where done),
    the rewards of each episode by seed, and what every step showed."""
    from baitball.learning.torchrl_env import TeamEnv

    env = TeamEnv(task, B, overrides=SMALL, groups="one")
    env.set_seed(seed)
    td = env.reset()
    rewards, log = defaultdict(list), []
    for _ in range(steps):
        seeds, alive = env.team.core.seeds.copy(), env.team.alive
        td.set(("agents", "action"), builtin(env))
        td, nxt = env.step_and_maybe_reset(td)
        reward = td["next", "agents", "reward"][..., 0].numpy()
        for b in range(B):
            rewards[int(seeds[b])].append(reward[b])
        log.append({"alive": alive, "mask": td["agents", "mask"].numpy(),
                    "obs": td["agents", "observation"].numpy(), "reward": reward,
                    "next_mask": td["next", "agents", "mask"].numpy(),
                    "next_obs": td["next", "agents", "observation"].numpy(),
                    "done": td["next", "done"][:, 0].numpy(),
                    "truncated": td["next", "truncated"][:, 0].numpy()})
        td = nxt
    return env, rewards, log


@pytest.fixture(scope="module", params=["hunt", "evade"])
def rollout(request):
    task, B, seed, steps = request.param, 6, 3, 800
    env, rewards, log = _rollout(task, B, seed, steps)
    # the same episodes by TeamBatch's own loop (its restart step earns nothing)
    team = TeamBatch(task, B, overrides=SMALL)
    team.reset(seed)
    ref, finished = defaultdict(list), []
    for _ in range(steps + 2):
        seeds, restarting = team.core.seeds.copy(), team._restart.copy()
        r = team.step(team.builtin_action().astype(np.float32))
        finished += r.finished
        for b in np.flatnonzero(~restarting):
            ref[int(seeds[b])].append(r.reward[b].astype(np.float32))
    return {"task": task, "env": env, "rewards": rewards, "log": log, "ref": ref,
            "finished": finished}


def test_builtin_rollout_reproduces_teambatch(rollout):
    got, ref = rollout["rewards"], rollout["ref"]
    assert set(got) == set(ref)
    assert len(got) >= 12        # six first episodes, each restarted once or more
    for seed, rewards in got.items():
        a, b = np.array(rewards), np.array(ref[seed])
        n = min(len(a), len(b))
        assert n > 0 and np.array_equal(a[:n], b[:n]), seed
    # the first episodes ended, each after its own number of steps, as in TeamBatch
    stats = {f["seed"]: f for f in rollout["finished"]}
    for f in rollout["env"].finished:
        assert f == stats[f["seed"]]
        assert len(got[f["seed"]]) == len(ref[f["seed"]]) == round(f["t_end"] / 0.1)
    assert len({f["t_end"] for f in rollout["env"].finished}) > 1
    assert any(f["kills"] for f in rollout["env"].finished)


def test_resets_are_partial_and_done_rows_terminated(rollout):
    log = rollout["log"]
    done = np.array([s["done"] for s in log])
    assert done.sum() >= 6 and (done.sum(axis=0) >= 1).all()   # every row ended once
    assert all(d.sum() < len(d) for d in done if d.any())   # one row at a time
    assert not np.array([s["truncated"] for s in log]).any()   # ended well before t_max
    # the step after a row's end shows its new episode in the game
    t, b = np.argwhere(done)[0]
    assert log[t + 1]["mask"][b].all()


def test_masks_match_teambatch_alive(rollout):
    log = rollout["log"]
    for prev, step, nxt in zip(log, log[1:], log[2:]):
        assert np.array_equal(step["mask"], step["alive"])
        # a masked learner earns nothing and shows zeros, but for its last observation
        # in the step after the one that took it out
        assert not step["reward"][~step["mask"]].any()
        left = prev["mask"] & ~step["mask"]
        assert np.array_equal(step["obs"][left], prev["next_obs"][left])
        assert not step["obs"][~step["mask"] & ~left].any()
        # the mask after a step is the alive grid before the next (rows not reset)
        keep = ~step["done"]
        assert np.array_equal(step["next_mask"][keep], nxt["alive"][keep])
    masked = np.array([~s["mask"] for s in log])
    if rollout["task"] == "evade":   # prey are killed one by one, their entries masked
        assert masked.any(axis=(0, 1)).sum() >= 2
        assert any(not s["obs"][~s["mask"]].any() for s in log if (~s["mask"]).any())
    else:                            # the pod is in the game until the hunt is over
        assert not masked.any()


def test_partial_reset_restarts_the_rows_only():
    import torch

    from baitball.learning.torchrl_env import TeamEnv

    task, B, seed = "evade", 3, 5
    env = TeamEnv(task, B, overrides=SMALL, groups="one")
    twin = TeamEnv(task, B, overrides=SMALL, groups="one")    # the same, never reset in between
    for e in (env, twin):
        e.set_seed(seed)
    td, td2 = env.reset(), twin.reset()
    assert env.team.core.seeds.tolist() == [5, 6, 7]
    for _ in range(20):
        for e, t in ((env, td), (twin, td2)):
            t.set(("agents", "action"), builtin(e))
        td, td2 = env.step(td)["next"].clone(), twin.step(td2)["next"].clone()
    before = td.clone()
    out = env.reset(td.set("_reset", torch.tensor([[False], [True], [False]])))
    new_seed = next_episode_seed(new_generator(seed))
    assert env.team.core.seeds.tolist() == [5, new_seed, 7]
    assert not out["done"].any()
    # row 1 is the first step of episode new_seed, the others are untouched
    fresh = TeamBatch(task, 1, overrides=SMALL)
    first = fresh.reset(new_seed)
    assert np.array_equal(out["agents", "observation"][1].numpy(), first[0])
    assert float(env.team.core.st.t[1]) == 0.0 and out["agents", "mask"][1].all()
    for k in (0, 2):
        assert torch.equal(out["agents", "observation"][k],
                           before["agents", "observation"][k])
    # and every row goes on as its episode alone: the other rows drew no extra noise
    for _ in range(30):
        a, a2, a1 = builtin(env), builtin(twin), fresh.builtin_action().astype(np.float32)
        td = env.step(out.set(("agents", "action"), a))
        td2 = twin.step(td2.set(("agents", "action"), a2))
        r1 = fresh.step(a1)
        got, ref = td["next", "agents", "reward"], td2["next", "agents", "reward"]
        assert torch.equal(got[[0, 2]], ref[[0, 2]])
        assert np.array_equal(got[1, :, 0].numpy(), r1.reward[0].astype(np.float32))
        out, td2 = td["next"].clone(), td2["next"].clone()


def test_an_ended_episode_stays_done_until_reset():
    import torch

    from baitball.learning.torchrl_env import TeamEnv

    env = TeamEnv("hunt", 2, overrides={**SMALL, "sim.t_max": 1.0}, groups="one")   # 10 steps
    env.set_seed(0)
    td = env.reset()
    for t in range(12):
        td = env.step(td.set(("agents", "action"), builtin(env)))
        nxt = td["next"]
        ended = t >= 9
        assert nxt["done"][:, 0].tolist() == [ended, ended]
        assert torch.equal(nxt["truncated"], nxt["done"])
        assert not nxt["terminated"].any()
        if ended:
            assert not nxt["agents", "mask"].any()
        obs = nxt["agents", "observation"].numpy()
        if t == 9:   # the last observation, not the masked zeros
            assert obs.any()
            assert np.array_equal(obs, env.team.core.observe())
        if t > 9:    # stepped again while over: everything masked
            assert not nxt["agents", "reward"].any() and not obs.any()
        td = nxt.clone()
    assert len(env.finished) == 2        # reported once, the step each ended
    out = env.reset(td.set("_reset", torch.ones(2, 1, dtype=torch.bool)))
    assert not out["done"].any() and out["agents", "mask"].all()


def test_agent_ends_cut_at_the_step_a_learner_leaves():
    # one episode, two learners over three steps: learner 1 is killed in step 0,
    # learner 0 is truncated at t_max in step 2
    import torch
    from tensordict import TensorDict

    from baitball.learning import torchrl_ppo

    mask = torch.tensor([[[True, False], [True, False], [False, False]]])
    root = torch.tensor([[[False], [False], [True]]])
    data = TensorDict({"next": {
        "agents": TensorDict({"mask": mask, "reward": torch.zeros(1, 3, 2, 1)},
                             batch_size=(1, 3, 2)),
        "done": root, "terminated": torch.zeros_like(root), "truncated": root}},
        batch_size=(1, 3))
    torchrl_ppo.agent_ends(data)
    done = data["next", "agents", "done"][0, :, :, 0]
    terminated = data["next", "agents", "terminated"][0, :, :, 0]
    assert done.tolist() == [[False, True], [False, True], [True, True]]
    assert terminated.tolist() == [[False, True], [False, True], [False, False]]


def _train(seed, monkeypatch=None, made=None, steps=1024):
    from baitball.learning import torchrl_ppo

    log = []
    if monkeypatch is not None:    # keep the actor the loop builds
        make = torchrl_ppo.make_actor
        monkeypatch.setattr(torchrl_ppo, "make_actor",
                            lambda *a, **k: made.append(make(*a, **k)) or made[-1])
    policy = torchrl_ppo.train_torchrl(
        {"task": "hunt", "num_episodes": 4, "overrides": SMALL}, steps, seed,
        hidden=(32, 32), frames_per_batch=512, minibatch=128, epochs=2,
        callback=lambda n, r, p: log.append((n, r, p.act(np.ones((1, p.meta["obs_dim"]))))))
    return policy, log


def test_train_returns_the_actors_deterministic_policy(tmp_path, monkeypatch):
    import torch
    from tensordict import TensorDict
    from torchrl.envs.utils import ExplorationType, set_exploration_type

    from baitball.learning.policy import Policy
    from baitball.learning.torchrl_env import TeamEnv

    made = []
    policy, log = _train(0, monkeypatch, made)
    actor = made[0]
    assert [n for n, _, _ in log] == [512, 1024]
    assert all(np.isfinite(r) for _, r, _ in log)
    assert not np.array_equal(log[0][2], log[1][2])    # the actor learned
    assert policy.meta["squash"] == "tanh" and policy.meta["interface"] == "torchrl"
    assert policy.meta["steps"] == 1024 and policy.team == "predators"
    loaded = Policy.load(policy.save(tmp_path / "policy.pt"))
    env = TeamEnv("hunt", 4, overrides=SMALL, groups="one")
    env.set_seed(9)
    obs = env.reset()["agents", "observation"].reshape(-1, env.team.obs_dim)
    far = torch.randn(64, obs.shape[1], generator=torch.Generator().manual_seed(0))
    obs = torch.cat([obs, 20 * far])
    with set_exploration_type(ExplorationType.DETERMINISTIC), torch.no_grad():
        td = TensorDict({"agents": TensorDict({"observation": obs},
                                              batch_size=obs.shape[:1])})
        want = actor(td)["agents", "action"].double().numpy()
    for p in (policy, loaded):
        assert np.abs(p.act(obs.numpy()) - want).max() < 1e-5


@pytest.mark.slow
def test_same_seed_same_curve():
    # the curve and the policy's action at each point of it: the same bit for bit from
    # the same seed, another from another seed (the returns alone can agree: a short
    # training may see no kill)
    curves = [[(n, r, a.tobytes()) for n, r, a in _train(seed)[1]] for seed in (3, 3, 4)]
    assert curves[0] == curves[1]
    assert curves[0] != curves[2]


def test_the_loss_leaves_masked_learners_out():
    import torch
    from tensordict import TensorDict

    from baitball.learning import torchrl_ppo
    from baitball.learning.torchrl_env import TeamEnv

    torch.manual_seed(0)
    env = TeamEnv("evade", 2, overrides=SMALL, groups="one")
    actor, critic = torchrl_ppo.make_actor(env, (16,)), torchrl_ppo.make_critic(env, (16,))
    loss = torchrl_ppo.make_loss(env, actor, critic)
    n, A, D = 8, env.n_agents, env.team.obs_dim
    mask = torch.rand(n, A) < 0.6
    data = TensorDict({"agents": TensorDict({"observation": torch.randn(n, A, D),
                                             "mask": mask}, batch_size=(n, A))},
                      batch_size=(n,))
    with torch.no_grad():
        actor(data)
    data["advantage"] = torch.randn(n, A, 1)
    data["value_target"] = torch.randn(n, A, 1)

    def losses(d):
        torch.manual_seed(1)    # the entropy's Monte-Carlo sample
        with torch.no_grad():
            out = torchrl_ppo.masked_loss(loss, d)
        return [out[k].item() for k in torchrl_ppo.LOSSES]

    base = losses(data)
    changed = data.clone()
    off = ~mask
    changed["advantage"][off] = 1e3
    changed["value_target"][off] = -1e3
    changed["agents", "observation"][off] = 1e2
    assert losses(changed) == base
    on = data.clone()
    on["advantage"][mask] += 1.0        # the learners in the game do count
    assert losses(on)[0] != base[0]
