"""Do the results converge as the navigation step dt shrinks? Mean kills, escapes and
t_end with standard errors per mode and dt over the same seeds, and each dt against the
next smaller one in standard errors of the difference.

    python scripts/dt_convergence.py [--seeds 100] [--first-seed 0] [--dt 0.2 0.1 0.05 0.025]
        [--mode unicycle point-mass] [--set key=value ...]
"""

from __future__ import annotations

import argparse
import sys

from outcomes import mean_se, se_apart

from baitball.config import load_config
from baitball.recorder import simulate

FIGURES = ("killed", "escaped", "t_end")


def figures(cfg, seeds: list[int]) -> dict:
    runs = [r.summary for r in simulate(cfg, seeds, record=False)]
    return {k: mean_se([s[k] for s in runs]) for k in FIGURES}


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--seeds", type=int, default=100)
    p.add_argument("--first-seed", type=int, default=0)
    p.add_argument("--dt", type=float, nargs="+", default=[0.2, 0.1, 0.05, 0.025])
    p.add_argument("--mode", nargs="+", default=["unicycle", "point-mass"])
    p.add_argument("--set", action="append", default=[], metavar="KEY=VALUE")
    a = p.parse_args(argv)
    seeds = list(range(a.first_seed, a.first_seed + a.seeds))
    print("| mode | dt [s] | kills | escapes | t_end [s] | vs the next dt (SE of the "
          "difference): kills, escapes, t_end |")
    print("|---|---:|---:|---:|---:|---|")
    for mode in a.mode:
        rows = [(dt, figures(load_config("paper", overrides=[f"sim.mode={mode}",
                                                            f"sim.dt={dt}", *a.set]), seeds))
                for dt in a.dt]
        for i, (dt, f) in enumerate(rows):
            cells = [f"{f[k][0]:.2f} +- {f[k][1]:.2f}" for k in FIGURES]
            diff = ""
            if i + 1 < len(rows):
                g = rows[i + 1][1]
                diff = ", ".join(f"{se_apart(f[k], g[k]):+.1f}" for k in FIGURES)
            print(f"| {mode} | {dt:g} | " + " | ".join(cells) + f" | {diff} |", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
