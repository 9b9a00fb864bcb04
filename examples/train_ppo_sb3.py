"""Recipe: learn the school (or both teams) with PPO from Python, on the engine's batch.

``baitball train`` does the same with logs, evaluations (which choose ``best.pt``) and
checkpoints; this is the few lines under it, to start from when trying another
learner. (The pod's recipe is the cross-entropy method over its decisions:
``examples/search_pod_cem.py``.) Install::

    pip install -e ".[rl]"

then, from the repository root::

    python examples/train_ppo_sb3.py --task evade --out out/evade.pt

1. ``TeamVecEnv`` shows each learning agent of each of ``B`` episodes as one entry of an
   SB3 ``VecEnv`` (parameter sharing): the 32 episodes here (``baitball train``'s
   default) are one engine batch, not copies of single episodes. Agents out of the game
   are masked (zero observation, no reward, done every step).
2. The rewards, actions, PPO settings and step count are the task's recipe, as
   ``baitball train`` takes them (``Task.rewards``, ``Task.action``, ``Task.ppo`` over
   ``PPO_DEFAULTS``, ``Task.recipe["steps"]``): residual desired velocities in units of
   ``v_max``, a correction to the paper's own command, so that a zero action flies the
   paper.
3. Observations are already scaled (metres by the arena, speeds by ``v_max``): no
   ``VecNormalize`` is needed, and the exported policy carries nothing but its weights.
4. The trained actor (the last, not the best of evaluations) is exported as a baitball
   policy file and flown against the paper's policy on the held-out seeds from 1000
   (``baitball evaluate`` does this with 95% intervals and the figures of merit).
"""

from __future__ import annotations

import argparse
from pathlib import Path

#: What the table prints: the statistics and the figures of merit (docs/learning.md)
FIGURES = ("kills", "escapes", "at_food", "food_time", "kill_rate")


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    # the tasks whose recipe is PPO's (hunt's is the cross-entropy method's)
    p.add_argument("--task", choices=["evade", "duel"], default="evade")
    p.add_argument("--steps", type=int, help="default: the task's recipe")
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
    env = TeamVecEnv(args.task, num_episodes=32, action=task.action)
    model = sb3_ppo(env, {**PPO_DEFAULTS, **task.ppo}, args.seed)
    model.learn(args.steps or task.recipe["steps"])
    policy = from_sb3(model, policy_meta(args.task, task.learners, env.team.core.obs_spec,
                                         action=task.action))
    policy.save(args.out)
    rep = evaluate(load_config("paper"), policy, episodes=args.episodes)
    for name, res in rep["results"].items():
        print(f"{name:>8}: " + ", ".join(f"{k} {res[k]['mean']:.2f}" for k in FIGURES)
              + f" over {args.episodes} episodes")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
