"""The three tracking laws flying the paper scenario (docs/model.md §3): for each law, the
speed achieved over the speed commanded (prey and predators, mean over the steps a
vehicle in play was commanded to move), kills and t_end with their standard errors, the
closest prey and predator pairs, the time in S2, attack starts from a closed ring and
first attacks in open water, over the same seeds in unicycle mode; a markdown table.

    python scripts/controllers.py [--seeds 100]
"""

from __future__ import annotations

import argparse
import sys

import numpy as np
from outcomes import mean_se
from story import story

from baitball.config import load_config
from baitball.geometry import norm
from baitball.recorder import simulate

LAWS = ("jiang-nijmeijer", "kanayama", "paper")


def speed_ratio(runs, group: str) -> float:
    """Achieved over commanded speed, pooled over the runs' steps where a vehicle of
    ``group`` ("prey" or "pred") in play was commanded faster than 0.05 m/s."""
    got, want = [], []
    for r in runs:
        tr = r.trajectory
        cmd, vel = norm(tr[f"{group}_vel_cmd"][1:]), norm(tr[f"{group}_vel"][1:])
        live = cmd > 0.05
        if group == "prey":
            live &= tr["prey_alive"][1:] & ~tr["prey_escaped"][1:]
        else:
            live &= tr["pred_state"][1:] != 4
        got.append(vel[live])
        want.append(cmd[live])
    return float(np.concatenate(got).sum() / np.concatenate(want).sum())


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--seeds", type=int, default=100)
    a = p.parse_args(argv)
    seeds = list(range(a.seeds))
    print(f"unicycle, seeds 0-{a.seeds - 1}\n")
    print("| law | speed achieved / commanded, prey / predators | kills | t_end [s] | "
          "closest prey / predators [m] | trap [pred-s] | ring closed at attack starts | "
          "first attacks in open water |")
    print("|" + "---|" * 8)
    for law in LAWS:
        cfg = load_config("paper", overrides=["sim.mode=unicycle",
                                              f"controller.kind={law}"])
        runs = simulate(cfg, seeds, record=True)
        kills = mean_se([r.summary["killed"] for r in runs])
        t_end = mean_se([r.summary["t_end"] for r in runs])
        s = story(cfg, seeds)
        print(f"| {law} | {speed_ratio(runs, 'prey'):.2f} / {speed_ratio(runs, 'pred'):.2f} "
              f"| {kills[0]:.2f} +- {kills[1]:.2f} | {t_end[0]:.1f} +- {t_end[1]:.1f} | "
              f"{s['min_prey']:.3f} / {s['min_pred']:.3f} | {s['trap']:.1f} | "
              f"{s['closed_ring']:.0%} | {s['open_water']:.0%} |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
