"""Learners that act as the built-in behaviour reproduce ``baitball run`` bit for bit.

The reference is ``baitball.recorder.simulate`` (what ``baitball run --seed S`` writes),
a separate code path: the engine's own ``step`` without any learner.
"""

from __future__ import annotations

import numpy as np
import pytest

from baitball.config import load_config
from baitball.envs import HuntVectorEnv, parallel_env
from baitball.recorder import simulate

from envhelpers import assert_same_trajectory, builtin_rollout, small_config


def test_paper_episode_reproduced_by_all_learners():
    """The paper scenario (unicycle, Jiang-Nijmeijer), a whole episode, every agent learning."""
    cfg = load_config()
    run = simulate(cfg, 5)[0]
    env = parallel_env(cfg, learners="all")
    steps = builtin_rollout(env, seed=5)
    assert_same_trajectory(steps, run.trajectory, cfg.prey.count)
    # the episode ended as the run did, and every agent left at its own event
    assert run.summary["end_reason"] in ("resolved", "t_max")
    last = steps[-1]
    flag = last["term"] if run.summary["end_reason"] == "resolved" else last["trunc"]
    assert all(flag[a] for a in last["agents"])


@pytest.mark.parametrize("learners", ["predators", "prey", ["predator_1", "prey_0", "prey_4"]])
def test_point_mass_learner_sets(learners):
    cfg = load_config(overrides=["sim.mode=point-mass", "sim.t_max=40"])
    run = simulate(cfg, 11)[0]
    steps = builtin_rollout(parallel_env(cfg, learners=learners), seed=11)
    tr = run.trajectory
    # prey learners may all leave before the end: compare the steps that were played
    T = len(steps)
    assert T <= len(tr["t"]) - 1
    short = {k: v[:T + 1] if isinstance(v, np.ndarray) and v.ndim and len(v) == len(tr["t"])
             else v for k, v in tr.items()}
    assert_same_trajectory(steps, short, cfg.prey.count)


def test_prey_leave_at_their_recorded_kill_or_escape():
    cfg = load_config(overrides=["sim.mode=point-mass"])
    tr = simulate(cfg, 2)[0].trajectory
    steps = builtin_rollout(parallel_env(cfg, learners="prey"), seed=2)
    dt = cfg.sim.dt
    for k in range(cfg.prey.count):
        name = f"prey_{k}"
        kt, et = tr["kill_time"][k], tr["escape_time"][k]
        left = [i for i, s in enumerate(steps) if name in s["agents"] and s["term"][name]]
        if np.isfinite(kt) or np.isfinite(et):
            t_event = kt if np.isfinite(kt) else et
            assert left == [int(round(t_event / dt)) - 1]
            reason = steps[left[0]]["infos"][name]["reason"]
            assert reason == ("killed" if np.isfinite(kt) else "escaped")
            # never seen again
            assert all(name not in s["agents"] for s in steps[left[0] + 1:])
        else:  # a survivor in the arena stays until the episode ends
            assert steps[-1]["term"].get(name) or steps[-1]["trunc"].get(name)


def test_vector_env_reproduces_each_seed_and_autoresets():
    """Every row, including the episodes started by autoreset, is its seed's run."""
    cfg = small_config(**{"sim.t_max": 3.0})
    B = 3
    envs = HuntVectorEnv(B, cfg, learners="all")
    obs, infos = envs.reset(seed=20)
    assert list(infos["episode_seed"]) == [20, 21, 22]
    N = cfg.prey.count
    played = {b: [] for b in range(B)}          # row -> list of (seed, positions)
    seeds = list(infos["episode_seed"])
    positions = {b: [envs.core.st.pos[b].copy()] for b in range(B)}
    for _ in range(75):                          # 2.5 episodes of 30 steps
        obs, rew, term, trunc, infos = envs.step(infos["builtin_action"])
        for b in range(B):
            if infos["episode_seed"][b] != seeds[b]:  # autoreset: a new episode starts
                assert rew[b] == 0.0 and not term[b] and not trunc[b]
                played[b].append((seeds[b], positions[b]))
                seeds[b] = infos["episode_seed"][b]
                positions[b] = []
            positions[b].append(envs.core.st.pos[b].copy())
    new_seeds = [s for b in range(B) for s, _ in played[b][1:]]
    assert len(new_seeds) == B and len(set(new_seeds) | {20, 21, 22}) == 2 * B
    for b in range(B):
        for seed, pos in played[b]:
            tr = simulate(cfg, int(seed))[0].trajectory
            ref = np.concatenate([tr["prey_pos"], tr["pred_pos"]], axis=1)
            got = np.stack(pos)
            assert got.shape[0] == ref.shape[0] == 31
            np.testing.assert_array_equal(got, ref)
            assert ref.shape[1] == N + cfg.predators.count


def test_vector_autoreset_seeds_follow_np_random():
    """Autoreset seeds are drawn from ``np_random`` seeded by ``reset(seed=S)``."""
    cfg = small_config(**{"sim.t_max": 0.5})
    a, b = HuntVectorEnv(2, cfg), HuntVectorEnv(2, cfg)
    seen = []
    for env in (a, b):
        _, info = env.reset(seed=4)
        got = []
        for _ in range(12):
            _, _, _, _, info = env.step(info["builtin_action"])
            got.append(tuple(info["episode_seed"]))
        seen.append(got)
    assert seen[0] == seen[1]
    assert len(set(seen[0])) == 3               # seeds (4, 5), then two autoresets
