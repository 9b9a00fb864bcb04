"""Do the results converge as the navigation step dt shrinks? Mean kills, escapes and
t_end with standard errors per mode and dt over the same seeds, and each dt against the
next smaller one in standard errors of the difference.

    python scripts/dt_convergence.py [--seeds 100] [--first-seed 0] [--dt 0.2 0.1 0.05 0.025]
        [--mode unicycle point-mass] [--food-error] [--set key=value ...]

``--food-error`` adds the school's mean food estimate error [m] as a last figure.
"""

from __future__ import annotations

import argparse
import sys

from outcomes import mean_se, se_apart

from baitball.config import load_config
from baitball.recorder import simulate

#: (label, figure of a run's summary, decimals)
FIGURES = [("kills", lambda s: s["killed"], 2), ("escapes", lambda s: s["escaped"], 2),
           ("t_end [s]", lambda s: s["t_end"], 2)]
FOOD_ERROR = ("food error [m]", lambda s: s["food_estimate_error"]["mean"], 3)


def figures(cfg, seeds: list[int], columns=FIGURES) -> list:
    runs = [r.summary for r in simulate(cfg, seeds, record=False)]
    return [mean_se([get(s) for s in runs]) for _, get, _ in columns]


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--seeds", type=int, default=100)
    p.add_argument("--first-seed", type=int, default=0)
    p.add_argument("--dt", type=float, nargs="+", default=[0.2, 0.1, 0.05, 0.025])
    p.add_argument("--mode", nargs="+", default=["unicycle", "point-mass"])
    p.add_argument("--food-error", action="store_true")
    p.add_argument("--set", action="append", default=[], metavar="KEY=VALUE")
    a = p.parse_args(argv)
    seeds = list(range(a.first_seed, a.first_seed + a.seeds))
    columns = FIGURES + ([FOOD_ERROR] if a.food_error else [])
    labels = [c[0] for c in columns]
    print(f"| mode | dt [s] | {' | '.join(labels)} | vs the next dt (SE of the difference): "
          f"{', '.join(lab.split(' [')[0] for lab in labels)} |")
    print("|---|---:|" + "---:|" * len(columns) + "---|")
    for mode in a.mode:
        rows = [(dt, figures(load_config("paper", overrides=[f"sim.mode={mode}",
                                                            f"sim.dt={dt}", *a.set]),
                             seeds, columns))
                for dt in a.dt]
        for i, (dt, f) in enumerate(rows):
            cells = [f"{m:.{d}f} +- {e:.{d}f}" for (m, e), (_, _, d) in zip(f, columns)]
            diff = ""
            if i + 1 < len(rows):
                diff = ", ".join(f"{se_apart(x, y):+.1f}" for x, y in zip(f, rows[i + 1][1]))
            print(f"| {mode} | {dt:g} | " + " | ".join(cells) + f" | {diff} |", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
