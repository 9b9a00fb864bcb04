"""Outcome statistics of the paper preset over seeds: mean and standard error of kills,
escapes, t_end and attacks, per mode (the check that a change of the model's numbers,
such as a new noise layout, leaves the outcomes where they were).

    python scripts/outcomes.py [--seeds 100] [--json FILE] [--compare FILE]

``--compare`` reads another run's JSON and prints each difference in standard errors
(the two runs' errors combined).
"""

from __future__ import annotations

import argparse
import json
import math
import sys

import numpy as np

from baitball.config import load_config
from baitball.engine import Runner, init

FIGURES = ("killed", "escaped", "t_end", "attacks")


def outcomes(mode: str, seeds: list[int]) -> dict:
    cfg = load_config("paper", overrides=[f"sim.mode={mode}"])
    run = Runner(*init(cfg, seeds))
    while not run.state.done.all():
        st = run.step()
    values = {"killed": (~st.alive).sum(axis=1), "escaped": st.escaped.sum(axis=1),
              "t_end": st.t, "attacks": st.attacks}
    return {k: mean_se(v) for k, v in values.items()}


def mean_se(values) -> list[float]:
    """Mean and standard error of the mean."""
    v = np.asarray(values, dtype=float)
    return [float(v.mean()), float(v.std(ddof=1) / math.sqrt(len(v)))]


def se_apart(a, b) -> float:
    """How many standard errors of their difference two ``mean_se`` figures lie apart."""
    se = math.hypot(a[1], b[1])
    return (a[0] - b[0]) / se if se else 0.0


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--seeds", type=int, default=100)
    p.add_argument("--json")
    p.add_argument("--compare")
    a = p.parse_args(argv)
    seeds = list(range(a.seeds))
    res = {mode: outcomes(mode, seeds) for mode in ("point-mass", "unicycle")}
    other = json.load(open(a.compare)) if a.compare else None
    for mode, figs in res.items():
        for k in FIGURES:
            m, se = figs[k]
            line = f"{mode:<10} {k:<8} {m:9.3f} +- {se:.3f}"
            if other:
                m2, se2 = other[mode][k]
                z = se_apart(figs[k], other[mode][k])
                line += f"   other {m2:9.3f} +- {se2:.3f}   diff {z:+.2f} SE"
            print(line)
    if a.json:
        with open(a.json, "w") as f:
            json.dump(res, f, indent=1)
    return 0


if __name__ == "__main__":
    sys.exit(main())
