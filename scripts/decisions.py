"""Measure the figures behind docs/model.md: each DECISION against its alternative.

Runs the paper scenario over seeds 0..9 (one batch per variant) and prints, per variant,
the range of the figures the acceptance criteria use. Usage:
``python scripts/decisions.py [--seeds 10]``.
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from baitball.config import load_config
from baitball.recorder import simulate

VARIANTS = {
    "preset (unicycle, jiang-nijmeijer)": [],
    "controller.kind=kanayama": ["controller.kind=kanayama"],
    "controller.kind=paper": ["controller.kind=paper"],
    "controller.kind=paper, eps=0.01": ["controller.kind=paper", "controller.paper.eps=0.01"],
    "point-mass": ["sim.mode=point-mass"],
    "point-mass, estimator=eq3": ["sim.mode=point-mass", "predators.estimator=eq3"],
    "unicycle, estimator=eq3": ["predators.estimator=eq3"],
    "point-mass, c3_rule=printed": ["sim.mode=point-mass", "predators.c3_rule=printed"],
    "unicycle, c3_rule=printed": ["predators.c3_rule=printed"],
    "point-mass, t_dwell=0": ["sim.mode=point-mass", "predators.t_dwell=0"],
}


def rng(values, fmt="{:.2f}"):
    v = np.asarray(values, dtype=float)
    return f"{fmt.format(v.min())}-{fmt.format(v.max())}"


def main():
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--seeds", type=int, default=10)
    ap.add_argument("--only", default=None, help="substring of the variants to run")
    args = ap.parse_args()
    seeds = list(range(args.seeds))
    print("| variant | resolved | t_end [s] | killed | attacks | min prey d | min pred d "
          "| speed ratio prey | S2 time [s] | wall [s] |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    for name, over in VARIANTS.items():
        if args.only and args.only not in name:
            continue
        cfg = load_config("paper", overrides=over)
        t0 = time.perf_counter()
        runs = [r.summary for r in simulate(cfg, seeds, record=False)]
        wall = time.perf_counter() - t0
        res = sum(s["end_reason"] == "resolved" for s in runs)
        tr = [s["tracking_rms"]["prey"]["speed_ratio"] for s in runs] if runs[0]["tracking_rms"] \
            else None
        print(f"| {name} | {res}/{len(runs)} | {rng([s['t_end'] for s in runs], '{:.0f}')} "
              f"| {rng([s['killed'] for s in runs], '{:.0f}')} "
              f"(mean {np.mean([s['killed'] for s in runs]):.1f}) "
              f"| {rng([s['attacks'] for s in runs], '{:.0f}')} "
              f"| {rng([s['min_prey_distance'] for s in runs])} "
              f"| {rng([s['min_predator_distance'] for s in runs])} "
              f"| {rng(tr) if tr else '-'} "
              f"| {rng([s['time_in_state']['S2'] for s in runs], '{:.0f}')} | {wall:.1f} |",
              flush=True)


if __name__ == "__main__":
    main()
