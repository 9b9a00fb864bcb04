"""Recipe: learn the pod's decisions with the cross-entropy method, from Python.

``baitball train hunt`` does the same with logs, an evaluation a generation on the
validation seeds (which chooses ``best.pt``), checkpoints and resuming; this is the few
lines under it, to start from when searching other decisions. Install::

    pip install -e ".[rl]"

then, from the repository root::

    python examples/search_pod_cem.py --out out/hunt.pt

1. The pod's decisions (``baitball.learning.decisions.SPACE``: when an attack is given
   up, how tight the trap is, what the pod does after an attack, ...) are coordinates
   of a unit cube; the search starts at the paper's values.
2. Each generation flies every candidate over the same episodes (common random numbers)
   and moves its Gaussian toward the best, by the task's score: kills a minute.
   Settings, steps and episodes are the task's recipe, as ``baitball train`` takes them
   (``CEM_DEFAULTS``, ``Task.recipe``).
3. The result is a policy file: a zero residual (the paper's flight) with the decisions,
   which flies in every interface and in ``baitball run`` as any policy does.
"""

from __future__ import annotations

import argparse
from pathlib import Path

#: What the table prints: the pod's figures
FIGURES = ("kills", "escapes", "t_end", "kill_rate")


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--steps", type=int, help="default: the task's recipe")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--out", type=Path, default=Path("out/hunt.pt"))
    p.add_argument("--train-episodes", type=int, default=32,
                   help="episodes of each candidate (default 32, baitball train's)")
    p.add_argument("--episodes", type=int, default=10, help="evaluation episodes")
    args = p.parse_args(argv)

    import numpy as np

    from baitball.config import load_config
    from baitball.envs.observations import ObsSpec
    from baitball.learning import cem, decisions
    from baitball.learning.evaluate import evaluate
    from baitball.learning.policy import Policy, policy_meta
    from baitball.learning.tasks import get_task

    task, cfg, hp = get_task("hunt"), load_config("paper"), cem.CEM_DEFAULTS
    rng = np.random.default_rng(args.seed)
    mean = decisions.encode(decisions.current(cfg, "predators"), "predators")
    std = np.full(mean.size, hp["sigma"])
    done, steps = 0, args.steps or task.recipe["steps"]
    while done < steps:  # a generation: candidates drawn, flown, the Gaussian moved
        mean, std, _, n = cem.generation(rng, mean, std, cfg, task, hp,
                                         args.train_episodes, task.rewards)
        done += n * cfg.predators.count
    spec = ObsSpec().for_world(cfg)
    policy = Policy.zero({**policy_meta("hunt", "predators", spec, action="residual",
                                        algo="cem", seed=args.seed),
                          "obs_dim": spec.dim,
                          "decisions": decisions.decode(mean, "predators")})
    policy.save(args.out)
    print("decisions:", decisions.describe(policy.decisions))
    rep = evaluate(cfg, policy, episodes=args.episodes)
    for name, res in rep["results"].items():
        print(f"{name:>8}: " + ", ".join(f"{k} {res[k]['mean']:.2f}" for k in FIGURES)
              + f" over {args.episodes} episodes")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
