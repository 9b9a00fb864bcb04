"""The BenchMARL table of docs/learning.md: MAPPO, IPPO and MASAC against the paper.

    python scripts/benchmarl_table.py [--frames 1000000] [--seeds 100] [--tasks hunt evade duel]
                                      [--algos mappo ippo masac] [--out out/benchmarl]

For each task and algorithm: one BenchMARL experiment (its own Experiment API, its
algorithm's and MLP's default configurations, seed 0) of ``--frames`` frames on the
paper scenario (unicycle), 32 episodes a worker, batches of 64 steps, and, to fit the
budget of a working day on 2 cores, 8 minibatch passes a batch (on-policy; BenchMARL's
default 45) or 64 optimiser steps (off-policy; its default 1,000), torch on one thread;
then its policies flown by :class:`baitball.learning.team.Pilot`
on the held-out seeds 1000 .. 1000 + K - 1 beside the paper's own policy on the same
seeds. Every cell is a mean and its 95% interval (Student's t) over the K episodes:
kills, the school's figures of merit (prey at the food at the end, prey-seconds at the
food) and the pod's (kills a minute). The Markdown table is printed and written to
``OUT/table.md`` (through a temporary file), with each experiment's wall time.
"""

from __future__ import annotations

import argparse
import os
import tempfile
import time
from pathlib import Path

from baitball.envs.core import build_config
from baitball.learning.evaluate import Chain, mean_ci, run_episodes
from baitball.learning.team import Pilot

#: The held-out seeds' first
FIRST_SEED = 1000
COLUMNS = (("kills", 2), ("at_food", 2), ("food_time", 0), ("kill_rate", 2))


def cell(values, digits: int) -> str:
    r = mean_ci(values)
    return f"{r['mean']:.{digits}f} [{r['lo']:.{digits}f}, {r['hi']:.{digits}f}]"


def row(task: str, who: str, frames: str, wall: str, eps: list) -> str:
    return (f"| {task} | {who} | {frames} | {wall} | "
            + " | ".join(cell([e[k] for e in eps], d) for k, d in COLUMNS) + " |")


def experiment(task: str, algo: str, frames: int, out: Path):
    from benchmarl.algorithms import IppoConfig, MappoConfig, MasacConfig
    from benchmarl.experiment import Experiment
    from benchmarl.models.mlp import MlpConfig

    from baitball.learning.benchmarl_tasks import BaitballTask, experiment_config

    algorithm = {"mappo": MappoConfig, "ippo": IppoConfig, "masac": MasacConfig}[algo]
    return Experiment(task=getattr(BaitballTask, task.upper()).get_task(),
                      algorithm_config=algorithm.get_from_yaml(),
                      model_config=MlpConfig.get_from_yaml(),
                      critic_model_config=MlpConfig.get_from_yaml(), seed=0,
                      config=experiment_config(out / f"{task}-{algo}", frames=frames,
                                               on_policy_n_minibatch_iters=8,
                                               off_policy_n_optimizer_steps=64))


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--frames", type=int, default=1_000_000)
    ap.add_argument("--seeds", type=int, default=100, help="held-out episodes, from 1000")
    ap.add_argument("--tasks", nargs="+", default=["hunt", "evade", "duel"])
    ap.add_argument("--algos", nargs="+", default=["mappo", "ippo", "masac"])
    ap.add_argument("--out", type=Path, default=Path("out/benchmarl"))
    args = ap.parse_args()
    import torch

    torch.set_num_threads(1)
    from baitball.learning.benchmarl_tasks import actor

    cfg = build_config(None, None)
    seeds = range(FIRST_SEED, FIRST_SEED + args.seeds)
    lines = [f"Held-out seeds {seeds[0]}-{seeds[-1]}, paper scenario (unicycle); mean "
             "[95% interval] over the episodes.", "",
             "| task | policy | frames | wall [min] | kills | at the food at the end | "
             "prey-s at the food | kills a minute |", "|---|---|---:|---:|---|---|---|---|"]
    for task in args.tasks:
        lines.append(row(task, "paper", "", "", run_episodes(cfg, seeds)))
        print(lines[-1], flush=True)
        for algo in args.algos:
            t0 = time.perf_counter()
            exp = experiment(task, algo, args.frames, args.out)
            exp.run()
            wall = (time.perf_counter() - t0) / 60
            pilots = [Pilot(cfg, g, actor(exp, g), action=exp.task.config.get(
                "action", exp.task.task.action)) for g in exp.group_map]
            eps = run_episodes(cfg, seeds, pilots[0] if len(pilots) == 1 else Chain(pilots))
            lines.append(row(task, algo.upper(), f"{exp.total_frames:,}", f"{wall:.1f}", eps))
            print(lines[-1], flush=True)
    args.out.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=args.out, prefix=".table.", suffix=".md")
    with os.fdopen(fd, "w") as f:
        f.write("\n".join(lines) + "\n")
    os.replace(tmp, args.out / "table.md")
    print("\n".join(lines))


if __name__ == "__main__":
    main()
