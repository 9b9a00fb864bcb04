"""Rewards and episode ends against the recorded run, computed a second way (loops)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from baitball.config import load_config
from baitball.envs import HuntEnv, parallel_env
from baitball.envs.rewards import RewardWeights
from baitball.recorder import simulate

from envhelpers import builtin_rollout, small_config

W = {"capture": 7.0, "team_capture": 1.5, "team_escape": -2.5, "closing": 2.0, "hunting": -0.7,
     "survival": 0.5, "food": 0.25, "at_food": 0.75, "lived": 6.0, "death": -4.0,
     "escape": 3.0}


def expected_rewards(cfg, tr, k, w):
    """Rewards of step k -> k+1 for every agent, from the recorded frames."""
    N, P = cfg.prey.count, cfg.predators.count
    x0, x1 = tr["prey_pos"][k], tr["prey_pos"][k + 1]
    p0, p1 = tr["pred_pos"][k], tr["pred_pos"][k + 1]
    alive0, alive1 = tr["prey_alive"][k], tr["prey_alive"][k + 1]
    esc0, esc1 = tr["prey_escaped"][k], tr["prey_escaped"][k + 1]
    t1 = tr["t"][k + 1]
    kills = [sum(1 for j in range(N) if tr["kill_time"][j] == t1 and tr["killer"][j] == l)
             for l in range(P)]
    escapes = sum(1 for j in range(N) if esc1[j] and not esc0[j])
    out = {}
    for l in range(P):
        active = [j for j in range(N) if alive0[j] and not esc0[j]]
        if active:
            q = min(active, key=lambda j: (math.dist(x0[j], p0[l]), j))
            a, b = x0[q], x1[q]
        else:
            a = b = tr["pred_home"][l]
        closing = math.dist(a, p0[l]) - math.dist(b, p1[l])
        out[f"predator_{l}"] = w["capture"] * kills[l] + w["team_capture"] * sum(kills) \
            + w["team_escape"] * escapes + w["closing"] * closing \
            + w["hunting"] * cfg.sim.dt * bool(active)
    food = tr["food"]
    # at the food: within food_tol, or the radius of the school in play (hexagonal
    # packing at spacing r) plus r / 2
    n_play = sum(bool(alive1[j] and not esc1[j]) for j in range(N))
    radius = cfg.prey.r * math.sqrt(n_play * math.sqrt(3.0) / (2.0 * math.pi))
    reach = max(cfg.sim.food_tol, radius + 0.5 * cfg.prey.r)
    last = k + 1 == len(tr["t"]) - 1  # the recording ends with the episode
    for j in range(N):
        killed = alive0[j] and not alive1[j]
        escaped = esc1[j] and not esc0[j]
        there = alive1[j] and not esc1[j] and math.dist(x1[j], food) <= reach
        out[f"prey_{j}"] = (w["survival"] * cfg.sim.dt * (not killed)
                            + w["food"] * (math.dist(x0[j], food) - math.dist(x1[j], food))
                            + w["at_food"] * cfg.sim.dt * there + w["lived"] * (last and there)
                            + w["death"] * killed + w["escape"] * escaped)
    return out


@pytest.mark.parametrize("seed", [2, 5])  # 5: five survivors at the food at the end
def test_rewards_match_second_implementation(seed):
    cfg = load_config(overrides=["sim.mode=point-mass"])
    run = simulate(cfg, seed)[0]
    tr = run.trajectory
    steps = builtin_rollout(parallel_env(cfg, learners="all", rewards=W), seed=seed)
    deaths = escapes = 0
    for k, s in enumerate(steps):
        exp = expected_rewards(cfg, tr, k, W)
        for a in s["agents"]:
            assert s["rewards"][a] == pytest.approx(exp[a], abs=1e-9), (k, a)
            reason = s["infos"][a].get("reason")
            deaths += reason == "killed"
            escapes += reason == "escaped"
    # the episode had kills, so the capture and death terms were exercised
    assert run.summary["killed"] > 0 and deaths == run.summary["killed"]
    assert escapes == run.summary["escaped"]
    if seed == 5:  # the prey still in the game at the end were paid for living
        lived = [a for a in steps[-1]["agents"] if a.startswith("prey")]
        assert len(lived) == run.summary["at_food"] == 5


def test_gym_team_reward_is_the_sum_over_members():
    cfg = small_config()
    env = HuntEnv(cfg, learners="predators")
    par = parallel_env(cfg, learners="predators")
    _, info = env.reset(seed=6)
    _, pinfo = par.reset(seed=6)
    for _ in range(40):
        _, r, term, trunc, info = env.step(info["builtin_action"])
        _, pr, *_ , pinfo = par.step({a: pinfo[a]["builtin_action"] for a in par.agents})
        assert r == pytest.approx(sum(pr.values()), abs=1e-12)


def test_truncation_at_t_max():
    cfg = small_config(**{"sim.t_max": 2.0})
    env = parallel_env(cfg, learners="predators")
    steps = builtin_rollout(env, seed=1)
    assert len(steps) == 20                       # t_max / dt steps
    last = steps[-1]
    assert all(last["trunc"].values()) and not any(last["term"].values())
    assert all(last["infos"][a]["reason"] == "t_max" for a in last["agents"])
    assert env.agents == []
    g = HuntEnv(cfg)
    _, info = g.reset(seed=1)
    flags = [g.step(info["builtin_action"])[2:4] for _ in range(20)]
    assert flags[-1] == (False, True) and all(f == (False, False) for f in flags[:-1])


def test_resolved_episode_terminates_everyone():
    cfg = load_config(overrides=["sim.mode=point-mass"])
    run = simulate(cfg, 5)[0]
    assert run.summary["end_reason"] == "resolved"
    steps = builtin_rollout(parallel_env(cfg, learners="predators"), seed=5)
    last = steps[-1]
    assert len(steps) == run.summary["steps"]
    assert all(last["term"].values()) and not any(last["trunc"].values())
    assert {last["infos"][a]["reason"] for a in last["agents"]} == {"resolved"}


def test_gym_prey_team_terminates_when_every_member_left():
    cfg = load_config(overrides=["sim.mode=point-mass"])
    run = simulate(cfg, 2)[0]
    tr = run.trajectory
    env = HuntEnv(cfg, learners="prey")
    obs, info = env.reset(seed=2)
    D = env.core.obs_spec.dim
    t_all_gone = max(np.nanmax(np.where(np.isfinite(tr["kill_time"]), tr["kill_time"], -1)),
                     np.nanmax(np.where(np.isfinite(tr["escape_time"]), tr["escape_time"], -1)))
    n = 0
    while True:
        obs, r, term, trunc, info = env.step(info["builtin_action"])
        n += 1
        present = obs.reshape(cfg.prey.count, D + 1)[:, 0]
        np.testing.assert_array_equal(present.astype(bool), info["present"])
        if term or trunc:
            break
    # in this episode every prey is killed or escapes: the last one's event ends the team's
    assert not (tr["prey_alive"][-1] & ~tr["prey_escaped"][-1]).any()
    assert term and not trunc and n == int(round(t_all_gone / cfg.sim.dt))


def test_reward_weights_validation():
    assert RewardWeights.from_mapping({"capture": 2}).capture == 2.0
    with pytest.raises(ValueError, match="rewards.speed: unknown"):
        RewardWeights.from_mapping({"speed": 1.0})
    with pytest.raises(ValueError, match="rewards.death: must be finite"):
        RewardWeights.from_mapping({"death": float("nan")})
