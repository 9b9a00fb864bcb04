"""``baitball train``: learn a task's policy (the ``[rl]`` extra)."""

from __future__ import annotations

from ._common import (add_config_arguments, check_replaceable, config_from_args, output_dir,
                      positive_int, seed_type, small_count)

NAME = "train"
HELP = ("learn a policy for a task (hunt: the pod, evade: the school, duel: both) with PPO "
        "or, for the pod's decisions, the cross-entropy method; writes policy.pt, curve.csv, "
        "TensorBoard logs and the resolved config")


def add_arguments(p):
    from ..learning.tasks import INTERFACES, TASKS  # light: no torch before a command runs
    p.add_argument("task", choices=list(TASKS), help="what is learned")
    p.add_argument("--algo", choices=["ppo", "cem"],
                   help="the learner: ppo over the actions, cem (the cross-entropy method) "
                   "over the team's decisions (default: the task's recipe, cem for hunt)")
    p.add_argument("--interface", choices=list(INTERFACES), default="sb3",
                   help="PPO through stable-baselines3 or TorchRL over the same batch "
                   "(default sb3; cem flies the engine's own episodes)")
    p.add_argument("--steps", type=positive_int, metavar="N",
                   help="environment steps of the learning agents (default: the task's "
                   "recipe, 5,000,000, or 30,000,000 for hunt)")
    p.add_argument("--seed", type=seed_type, default=0, help="training seed (default 0)")
    p.add_argument("--out", default="out/train", metavar="DIR",
                   help="training directory, its previous training replaced (default "
                   "out/train)")
    p.add_argument("--action", choices=["residual", "absolute"],
                   help="residual: the action corrects the paper's command; absolute: it is "
                   "the command (default: the task's, docs/learning.md)")
    p.add_argument("--episodes", type=small_count, default=32, metavar="B",
                   help="episodes stepped together, or each candidate's under cem "
                   "(default 32)")
    p.add_argument("--eval-every", type=positive_int, metavar="N",
                   help="steps between evaluations (default: the task's recipe; a tenth "
                   "of --steps when --steps is given)")
    p.add_argument("--eval-episodes", type=small_count, metavar="K",
                   help="episodes of each evaluation (default: the task's recipe, 32 or 16)")
    p.add_argument("--threads", type=small_count, default=1,
                   help="torch threads (default 1; the engine has its own)")
    p.add_argument("--resume", action="store_true",
                   help="continue the training in --out up to --steps in all, from its "
                   "last checkpoint, with its own task settings and configuration")
    add_config_arguments(p)
    p.add_argument("--quiet", action="store_true", help="no progress bar on stderr")


def main(args) -> int:
    from ..progress import progress_bar
    from ..storage import DirLock
    from ..learning import require_rl
    require_rl()
    from ..learning.train import train

    from ..errors import UsageError
    if args.resume and (args.config or args.overrides or args.preset != "paper"):
        raise UsageError("--resume: the training goes on with its own configuration "
                         "(config.yaml); no --preset, --config or --set")
    cfg = None if args.resume else config_from_args(args)
    out = output_dir(args.out)
    from ..learning.tasks import get_task
    task = get_task(args.task)
    algo, steps, every, episodes = recipe(task, args)
    if args.resume:
        from ..learning.train import check_resume
        try:
            check_resume(out, task, steps)
        except ValueError as exc:
            raise UsageError(str(exc)) from None
    with DirLock(out, "train"):
        check_replaceable(out, "train")
        with progress_bar("train", quiet=args.quiet) as bar:
            row = train(task, out, steps=steps, seed=args.seed,
                        interface=args.interface, algo=algo, episodes=args.episodes,
                        action=args.action,
                        config=cfg, eval_every=every,
                        eval_episodes=episodes, threads=args.threads,
                        progress=bar, resume=args.resume)
    print(f"{args.task}: {row['steps']:,} steps in {row['wall_s']:.0f} s; evaluation over "
          f"{episodes} episodes: kills {row['kills']:.2f}, escapes "
          f"{row['escapes']:.2f}, survivors {row['survivors']:.2f} -> {out}")
    return 0


def recipe(task, args) -> tuple:
    """``algo``, ``steps``, ``eval_every`` and ``eval_episodes``: those given, else the
    task's recipe's (an evaluation a tenth of the way when only ``--steps`` is given);
    another learner than the recipe's needs its own ``--steps``."""
    from ..errors import UsageError
    r = task.recipe
    algo = args.algo or r.get("algo", "ppo")
    if algo != r.get("algo", "ppo") and args.steps is None:
        raise UsageError(f"--steps: {task.name}'s recipe is {r.get('algo', 'ppo')}'s; "
                         f"give the steps of --algo {algo}")
    steps = args.steps or r["steps"]
    every = args.eval_every or (r["eval_every"] if args.steps is None else None)
    return algo, steps, every, args.eval_episodes or r["eval_episodes"]
