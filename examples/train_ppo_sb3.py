"""Recipe: train the predator pod with PPO (Stable-Baselines3) against the paper's prey.

Not run in CI (it needs PyTorch and takes hours of CPU for a useful policy). Install::

    pip install -e ".[envs]" stable-baselines3

then, from the repository root::

    python examples/train_ppo_sb3.py --steps 200000 --out out/ppo-predators
    python examples/train_ppo_sb3.py --evaluate out/ppo-predators

What it does:

1. ``baitball/Hunt-v0`` with ``learners="predators"``: the six predators are one agent
   (observation ``6 * (D + 1)``, action ``(6, 2)``), the sixteen prey follow the paper.
   Point-mass mode and ``t_max = 120 s`` keep episodes short; drop both overrides to
   train in the paper's unicycle setting.
2. ``RescaleAction`` maps the policy's ``[-1, 1]`` to the desired velocity in m/s (the
   environment keeps physical units so the built-in command replays ``baitball run``).
3. ``VecNormalize`` normalises observations and rewards (positions are in metres).
4. PPO with an MLP policy; evaluation compares the trained pod with the paper's.

A multi-agent variant with one shared policy per predator: build
``baitball.envs.parallel_env(learners="predators")`` and convert it with SuperSuit
(``pettingzoo_env_to_vec_env_v1`` then ``concat_vec_envs_v1(..., base_class=
"stable_baselines3")``); every predator has the same observation and action spaces.
"""

from __future__ import annotations

import argparse
from pathlib import Path

import gymnasium
import numpy as np

import baitball.envs  # noqa: F401  (registers baitball/Hunt-v0)

ENV_KWARGS = {"learners": "predators", "sim__mode": "point-mass", "sim__t_max": 120.0}


def make_env(n_envs: int, seed: int):
    from stable_baselines3.common.env_util import make_vec_env

    return make_vec_env("baitball/Hunt-v0", n_envs=n_envs, seed=seed, env_kwargs=ENV_KWARGS,
                        wrapper_class=gymnasium.wrappers.RescaleAction,
                        wrapper_kwargs={"min_action": -1.0, "max_action": 1.0})


def train(steps: int, out: Path, n_envs: int, seed: int) -> None:
    from stable_baselines3 import PPO
    from stable_baselines3.common.vec_env import VecNormalize

    env = VecNormalize(make_env(n_envs, seed), norm_obs=True, norm_reward=True)
    model = PPO("MlpPolicy", env, n_steps=512, batch_size=256, gamma=0.99, seed=seed,
                verbose=1)
    model.learn(total_timesteps=steps)
    out.mkdir(parents=True, exist_ok=True)
    model.save(out / "model")
    env.save(str(out / "vecnormalize.pkl"))


def evaluate(out: Path, episodes: int) -> None:
    from stable_baselines3 import PPO
    from stable_baselines3.common.vec_env import VecNormalize

    env = VecNormalize.load(str(out / "vecnormalize.pkl"), make_env(1, 10_000))
    env.training, env.norm_reward = False, False
    model = PPO.load(out / "model")
    raw = gymnasium.make("baitball/Hunt-v0", **ENV_KWARGS)
    for name in ("trained", "paper"):
        kills = []
        for ep in range(episodes):
            obs, info = raw.reset(seed=10_000 + ep)
            done = False
            while not done:
                if name == "paper":
                    action = info["builtin_action"]
                else:
                    a, _ = model.predict(env.normalize_obs(obs[None]), deterministic=True)
                    low, high = raw.action_space.low, raw.action_space.high
                    action = low + (a[0] + 1.0) * 0.5 * (high - low)   # undo RescaleAction
                obs, _, term, trunc, info = raw.step(action)
                done = term or trunc
            kills.append(int((~raw.unwrapped.core.st.alive[0]).sum()))
        print(f"{name:>8}: mean kills {np.mean(kills):.2f} over {episodes} episodes")


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--steps", type=int, default=200_000)
    p.add_argument("--envs", type=int, default=8)
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--out", type=Path, default=Path("out/ppo-predators"))
    p.add_argument("--evaluate", type=Path, metavar="DIR", help="evaluate a trained model")
    p.add_argument("--episodes", type=int, default=10)
    args = p.parse_args(argv)
    if args.evaluate:
        evaluate(args.evaluate, args.episodes)
    else:
        train(args.steps, args.out, args.envs, args.seed)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
