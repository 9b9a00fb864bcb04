"""Do the results converge as the navigation step dt shrinks? Mean kills, escapes and
t_end with standard errors per mode and dt over the same seeds, and each dt against the
next smaller one in standard errors of their paired difference (the same seed at both
steps, the mean of the seeds' differences over its standard error).

    python scripts/dt_convergence.py [--seeds 100] [--first-seed 0] [--dt 0.2 0.1 0.05 0.025]
        [--mode unicycle point-mass] [--food-error] [--set key=value ...]

``--food-error`` adds the school's mean food estimate error [m] as a last figure. Under
the table, the Holm correction over every comparison made (figures x pairs of dt x
modes): each comparison's two-sided normal p-value, Holm-adjusted, against the level of
two standard errors (0.0455); "agree" when no adjusted p-value falls below it.
"""

from __future__ import annotations

import argparse
import sys

import math

import numpy as np
from outcomes import mean_se
from scipy.stats import norm

from baitball.config import load_config
from baitball.recorder import simulate

#: (label, figure of a run's summary, decimals)
FIGURES = [("kills", lambda s: s["killed"], 2), ("escapes", lambda s: s["escaped"], 2),
           ("t_end [s]", lambda s: s["t_end"], 2)]
FOOD_ERROR = ("food error [m]", lambda s: s["food_estimate_error"]["mean"], 3)


#: The two-sided level of two standard errors
LEVEL = 2.0 * norm.sf(2.0)


def figures(cfg, seeds: list[int], columns=FIGURES) -> np.ndarray:
    """(figures, seeds) the runs' values."""
    runs = [r.summary for r in simulate(cfg, seeds, record=False)]
    return np.array([[get(s) for s in runs] for _, get, _ in columns], dtype=float)


def paired_z(x: np.ndarray, y: np.ndarray) -> float:
    """The mean of the seeds' differences ``x - y`` in its standard errors (0 if none)."""
    d = x - y
    se = d.std(ddof=1) / math.sqrt(len(d))
    return float(d.mean() / se) if se > 0 else 0.0


def holm(p: list[float]) -> list[float]:
    """Holm's step-down adjusted p-values, in the order given."""
    order = np.argsort(p)
    adj, run = np.empty(len(p)), 0.0
    for i, j in enumerate(order):
        run = max(run, min(1.0, (len(p) - i) * p[j]))
        adj[j] = run
    return adj.tolist()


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
    tests = []
    for mode in a.mode:
        rows = [(dt, figures(load_config("paper", overrides=[f"sim.mode={mode}",
                                                            f"sim.dt={dt}", *a.set]),
                             seeds, columns))
                for dt in a.dt]
        for i, (dt, f) in enumerate(rows):
            cells = [f"{m:.{d}f} +- {e:.{d}f}"
                     for (m, e), (_, _, d) in zip(map(mean_se, f), columns)]
            diff = ""
            if i + 1 < len(rows):
                z = [paired_z(x, y) for x, y in zip(f, rows[i + 1][1])]
                tests += [(mode, dt, rows[i + 1][0], lab, zi) for lab, zi in zip(labels, z)]
                diff = ", ".join(f"{zi:+.1f}" for zi in z)
            print(f"| {mode} | {dt:g} | " + " | ".join(cells) + f" | {diff} |", flush=True)
    p = [2.0 * norm.sf(abs(t[-1])) for t in tests]
    adj = holm(p)
    # the largest difference is the least raw p: Holm's running maximum ties adjusted ones
    worst = int(np.argmin(p)) if adj else None
    print(f"\nHolm over {len(tests)} comparisons, level {LEVEL:.4f} (two standard errors): "
          + ("agree" if not adj or min(adj) >= LEVEL else "DISAGREE")
          + (f"; the largest paired difference {tests[worst][3]} of {tests[worst][0]} from dt "
             f"{tests[worst][1]:g} to {tests[worst][2]:g}: {tests[worst][4]:+.2f} SE, adjusted p "
             f"{adj[worst]:.3f}" if adj else ""))
    return 0


if __name__ == "__main__":
    sys.exit(main())
