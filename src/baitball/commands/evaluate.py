"""``baitball evaluate``: a learned policy against the paper's and random actions."""

from __future__ import annotations

import contextlib
import json
import os
from pathlib import Path

from ._common import (add_config_arguments, add_force_argument, config_from_args, number,
                      output_file, seed_type)

NAME = "evaluate"
HELP = ("fly a learned policy, the paper's policy and random actions on the same seeds; "
        "means and 95 percent intervals of kills, escapes, survivors, t_end and attacks")

#: Most episodes per policy (as many as a sweep's points)
MAX_EPISODES = 100_000


def add_arguments(p):
    p.add_argument("policy", metavar="DIR_OR_POLICY",
                   help="a training directory (baitball train --out) or a policy file")
    p.add_argument("--episodes", type=number(int, 1, strict=False, maximum=MAX_EPISODES),
                   default=100, metavar="K", help=f"episodes per policy (default 100, at "
                   f"most {MAX_EPISODES:,})")
    p.add_argument("--first-seed", type=seed_type, default=1000,
                   help="seeds first-seed .. first-seed + K - 1 (default 1000: held out "
                   "from every training and its choice of checkpoint)")
    p.add_argument("--out", metavar="FILE", help="the JSON written (default "
                   "evaluation.json in the training directory, or beside the policy file)")
    add_force_argument(p)
    add_config_arguments(p)
    p.epilog = ("The configuration is the training's config.yaml when DIR has one and "
                "no --config is given.")


def main(args) -> int:
    from ..learning import require_rl
    require_rl()
    from ..learning.evaluate import evaluate, table
    from ..learning.policy import Policy
    from ..storage import DirLock, single_output

    src = Path(args.policy)
    Policy.load(src)  # a problem with the policy is named first
    default = (src / "evaluation.json" if src.is_dir()
               else src.with_name(f"{src.stem}.evaluation.json"))
    out = output_file(Path(args.out) if args.out else default, command="evaluate",
                      force=args.force)
    # a training directory is read under its lock: shared, or the writer's when the
    # report goes into it; a train replacing it meanwhile is refused
    if src.is_dir():
        inside = Path(os.path.realpath(out.parent)) == Path(os.path.realpath(src))
        lock = DirLock(src, "evaluate", shared=not inside)
    else:
        lock = contextlib.nullcontext()
    with lock:
        policy = Policy.load(src)
        if args.config is None and src.is_dir() and (src / "config.yaml").is_file():
            args.config = str(src / "config.yaml")
        cfg = config_from_args(args)
        report = evaluate(cfg, policy, episodes=args.episodes, first_seed=args.first_seed)
        report["policy"] = str(src)
        with single_output(out, "evaluate", args.force) as tmp:
            tmp.write_bytes((json.dumps(report, indent=1) + "\n").encode())
    print(table(report))
    print(f"-> {out}")
    return 0
