"""Training throughput: PPO through baitball's batched adapter beside the per-episode recipe.

Prints, for each way of training, the environment steps of the learning agents per
second of training (rollouts and updates both counted, as SB3's ``fps`` counts them):

- ``TeamVecEnv`` (SB3, parameter sharing over the engine's batch), the school
  (``evade``: 32 episodes x 16 prey) and the pod (``hunt``: 32 x 6), with the share of
  those steps taken by agents still in the game;
- the TorchRL ``EnvBase`` with its PPO loop, on the same batch;
- the per-episode recipe it replaces: ``make_vec_env("baitball/Hunt-v0", n_envs=8)``,
  the pod as one agent of 8 separate single-episode copies (each of its steps counted as
  six agent steps).

- each adapter alone, stepped with actions drawn in advance (no learner): what the
  adapter costs over the engine;
- the engine alone on the same batch (``baitball.recorder.simulate`` of 32 episodes,
  the paper's policies, nothing recorded), each step of an episode counted as a step
  of each of the task's learners: the raw rate the adapters are measured against.

The ratios are to the recipe and to the raw engine, measured in the same run. Paper
scenario (unicycle), a 64 x 64 MLP, torch on one thread. Run from the repository root::

    python benchmarks/learning.py [--seconds 30]
"""

from __future__ import annotations

import argparse
import time

import numpy as np


def sb3_team(task: str, seconds: float) -> tuple[float, float]:
    from stable_baselines3 import PPO
    from stable_baselines3.common.callbacks import BaseCallback

    from baitball.learning.sb3 import TeamVecEnv

    env = TeamVecEnv(task, 32)
    model = PPO("MlpPolicy", env, n_steps=64, batch_size=4096, n_epochs=4, seed=0,
                policy_kwargs={"log_std_init": -1.0})
    alive = []

    class Live(BaseCallback):
        def _on_step(self):
            alive.append(np.mean([i["alive"] for i in self.locals["infos"]]))
            return True

    model.learn(64 * env.num_envs, callback=Live())  # warm: compile and first rollout
    t0, n0 = time.perf_counter(), model.num_timesteps
    while time.perf_counter() - t0 < seconds:
        model.learn(64 * env.num_envs, reset_num_timesteps=False, callback=Live())
    return (model.num_timesteps - n0) / (time.perf_counter() - t0), float(np.mean(alive))


def torchrl_team(task: str, seconds: float) -> float:
    from baitball.learning.torchrl_ppo import train_torchrl

    A = 16 if task == "evade" else 6  # a TorchRL frame is one step of the A learners
    seen = []

    def callback(steps, reward, policy):
        seen.append((time.perf_counter(), steps))

    team = {"task": task, "num_episodes": 32}
    frames = 64 * 32
    train_torchrl(team, frames, 0, callback=callback, frames_per_batch=frames)  # warm
    seen.clear()
    t0 = time.perf_counter()
    while not seen or seen[-1][0] - t0 < seconds:
        train_torchrl(team, frames, 0, callback=callback, frames_per_batch=frames)
    return A * frames * len(seen) / (seen[-1][0] - t0)


def adapters(task: str, seconds: float) -> dict:
    """Agent steps/s of the SB3 and TorchRL adapters stepped alone (32 episodes)."""
    import torch

    from baitball.learning.sb3 import TeamVecEnv
    from baitball.learning.torchrl_env import TeamEnv

    rng = np.random.default_rng(0)
    out = {}
    env = TeamVecEnv(task, 32)
    env.seed(0)
    env.reset()
    pool = rng.uniform(-1, 1, (64, env.num_envs, 2)).astype(np.float32)
    n, t0 = 0, time.perf_counter()
    while time.perf_counter() - t0 < seconds:
        env.step(pool[n % 64])
        n += 1
    out["SB3 TeamVecEnv"] = n * env.num_envs / (time.perf_counter() - t0)
    tenv = TeamEnv(task, 32)
    (group,) = tenv.group_map
    td = tenv.reset()
    A = len(tenv.group_map[group])
    pool = torch.from_numpy(rng.uniform(-1, 1, (64, 32, A, 2)).astype(np.float32))
    n, t0 = 0, time.perf_counter()
    while time.perf_counter() - t0 < seconds:
        td.set((group, "action"), pool[n % 64])
        td = tenv.step_and_maybe_reset(td)[1]
        n += 1
    out["TorchRL TeamEnv"] = n * 32 * A / (time.perf_counter() - t0)
    return out


def raw_engine(task: str, seconds: float) -> float:
    from baitball.config import load_config
    from baitball.learning.tasks import get_task
    from baitball.recorder import simulate

    cfg = load_config("paper")
    A = {"prey": cfg.prey.count, "predators": cfg.predators.count}[get_task(task).learners]
    simulate(cfg, [0], record=False)  # warm: compile
    steps, seed = 0, 0
    t0 = time.perf_counter()
    while time.perf_counter() - t0 < seconds:
        runs = simulate(cfg, list(range(seed, seed + 32)), record=False)
        steps += sum(round(r.summary["t_end"] / cfg.sim.dt) for r in runs) * A
        seed += 32
    return steps / (time.perf_counter() - t0)


def recipe(seconds: float) -> float:
    import gymnasium
    from stable_baselines3 import PPO
    from stable_baselines3.common.env_util import make_vec_env

    import baitball.envs  # noqa: F401

    env = make_vec_env("baitball/Hunt-v0", n_envs=8, seed=0,
                       env_kwargs={"learners": "predators"},
                       wrapper_class=gymnasium.wrappers.RescaleAction,
                       wrapper_kwargs={"min_action": -1.0, "max_action": 1.0})
    model = PPO("MlpPolicy", env, n_steps=256, batch_size=256, seed=0)
    model.learn(2048)
    t0, n0 = time.perf_counter(), model.num_timesteps
    while time.perf_counter() - t0 < seconds:
        model.learn(2048, reset_num_timesteps=False)
    return 6 * (model.num_timesteps - n0) / (time.perf_counter() - t0)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seconds", type=float, default=30.0)
    args = ap.parse_args()
    import torch
    torch.set_num_threads(1)
    base = recipe(args.seconds)
    raw = {task: raw_engine(task, args.seconds) for task in ("evade", "hunt")}
    print(f"{'way':<42}{'agent steps/s':>15}{'in game':>10}{'ratio':>8}{'of raw':>8}")
    print(f"{'recipe: make_vec_env, 8 copies, pod as one':<42}{base:>15,.0f}{'':>10}{1:>8.1f}")
    for task in ("evade", "hunt"):
        print(f"{'engine alone, ' + task + ' learners counted':<42}{raw[task]:>15,.0f}"
              f"{'':>10}{raw[task] / base:>8.1f}{1:>8.0%}")
    for task in ("evade", "hunt"):
        for way, fps in adapters(task, args.seconds).items():
            print(f"{way + ' stepped alone, ' + task:<42}{fps:>15,.0f}{'':>10}"
                  f"{fps / base:>8.1f}{fps / raw[task]:>8.0%}")
    for task in ("evade", "hunt"):
        fps, live = sb3_team(task, args.seconds)
        print(f"{'SB3 TeamVecEnv, ' + task:<42}{fps:>15,.0f}{live:>10.0%}{fps / base:>8.1f}"
              f"{fps / raw[task]:>8.0%}")
    for task in ("evade", "hunt"):
        try:
            fps = torchrl_team(task, args.seconds)
        except ImportError as exc:
            print(f"TorchRL, {task}: not installed ({exc})")
            continue
        print(f"{'TorchRL EnvBase + PPO, ' + task:<42}{fps:>15,.0f}{'':>10}{fps / base:>8.1f}"
              f"{fps / raw[task]:>8.0%}")


if __name__ == "__main__":
    main()
