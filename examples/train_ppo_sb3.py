"""Recipe: learn the school (or the pod) with PPO from Python, on the engine's batch.

``baitball train`` does the same with logs, evaluations and checkpoints; this is the
few lines under it, to start from when trying another learner. Install::

    pip install -e ".[rl]"

then, from the repository root::

    python examples/train_ppo_sb3.py --task evade --steps 12000000 --out out/evade.pt

1. ``TeamVecEnv`` shows each learning agent of each of ``B`` episodes as one entry of an
   SB3 ``VecEnv`` (parameter sharing): the 16 episodes here (``baitball train``'s
   default) are one engine batch, not copies of single episodes. Agents out of the game
   are masked (zero observation, no reward, done every step).
2. The actions and PPO settings are the task's, as ``baitball train`` takes them
   (``Task.action``, ``Task.ppo`` over ``PPO_DEFAULTS``): ``evade`` absolute desired
   velocities in units of ``v_max``, ``hunt`` and ``duel`` residual ones, a correction
   to the paper's own command, so that a zero action flies the paper.
3. Observations are already scaled (metres by the arena, speeds by ``v_max``): no
   ``VecNormalize`` is needed, and the exported policy carries nothing but its weights.
4. The trained actor is exported as a baitball policy file and flown against the
   paper's policy on the same seeds (``baitball evaluate`` does this with 95% CIs).
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--task", choices=["hunt", "evade", "duel"], default="evade")
    p.add_argument("--steps", type=int, default=200_000)
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--out", type=Path, default=Path("out/evade.pt"))
    p.add_argument("--episodes", type=int, default=10, help="evaluation episodes")
    args = p.parse_args(argv)

    from baitball.config import load_config
    from baitball.learning.evaluate import evaluate
    from baitball.learning.policy import from_sb3, policy_meta
    from baitball.learning.sb3 import TeamVecEnv
    from baitball.learning.tasks import get_task
    from baitball.learning.train import PPO_DEFAULTS, sb3_ppo

    task = get_task(args.task)
    env = TeamVecEnv(args.task, num_episodes=16, action=task.action)
    model = sb3_ppo(env, {**PPO_DEFAULTS, **task.ppo}, args.seed)
    model.learn(args.steps)
    policy = from_sb3(model, policy_meta(args.task, task.learners, env.team.core.obs_spec,
                                         action=task.action))
    policy.save(args.out)
    rep = evaluate(load_config("paper"), policy, episodes=args.episodes)
    for name, res in rep["results"].items():
        print(f"{name:>8}: kills {res['kills']['mean']:.2f}, escapes "
              f"{res['escapes']['mean']:.2f} over {args.episodes} episodes")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
