"""The story of the paper preset's hunt over seeds, against the bait ball's acceptance
figures: runs resolved, predators home, survivors at the food, runs with two attacks or
more, attack starts from a closed ring (largest gap <= 90 deg), first attacks in open
water (the orbit r2 about the school inside the arena), escapes by side, the closest
pairs, trap and re-chase times.

    python scripts/story.py [--seeds 100] [--mode unicycle] [--set key=value ...]
"""

from __future__ import annotations

import argparse
import sys
from collections import Counter

import numpy as np

from baitball.config import load_config
from baitball.metrics import RING_CLOSED_DEG, SIDES
from baitball.recorder import simulate


def story(cfg, seeds: list[int]) -> dict:
    runs = [r.summary for r in simulate(cfg, seeds, record=False)]
    starts = [a for s in runs for a in s["attack_starts"]]
    firsts = [s["attack_starts"][0] for s in runs if s["attack_starts"]]
    sides = Counter()
    for s in runs:
        sides.update(s["escapes_by_side"])
    share = lambda xs: float(np.mean(xs)) if len(xs) else float("nan")  # noqa: E731
    return {
        "runs": len(runs),
        "resolved": share([s["end_reason"] == "resolved" for s in runs]),
        "home": share([s["max_home_error"] <= cfg.sim.home_tol for s in runs]),
        "food": share([s["max_food_error"] <= cfg.sim.food_tol for s in runs]),
        "two_attacks": share([s["attacks"] >= 2 for s in runs]),
        "closed_ring": share([a["ring_gap_deg"] <= RING_CLOSED_DEG for a in starts]),
        "gap_median": float(np.median([a["ring_gap_deg"] for a in starts])) if starts
        else float("nan"),
        "open_water": share([a["edge_distance"] >= cfg.predators.r2 for a in firsts]),
        "escapes": {side: sides[side] for side in SIDES},
        "min_prey": min((s["min_prey_distance"] or np.inf) for s in runs),
        "min_pred": min((s["min_predator_distance"] or np.inf) for s in runs),
        "kills": float(np.mean([s["killed"] for s in runs])),
        "t_end": float(np.mean([s["t_end"] for s in runs])),
        "trap": float(np.mean([s["story"]["trap_time"] for s in runs])),
        "rechase": float(np.mean([s["story"]["rechase_time"] for s in runs])),
    }


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--seeds", type=int, default=100)
    p.add_argument("--mode", choices=("unicycle", "point-mass", "both"), default="both")
    p.add_argument("--set", action="append", default=[], metavar="KEY=VALUE")
    a = p.parse_args(argv)
    modes = ("unicycle", "point-mass") if a.mode == "both" else (a.mode,)
    for mode in modes:
        cfg = load_config("paper", overrides=[f"sim.mode={mode}", *a.set])
        r = story(cfg, list(range(a.seeds)))
        print(f"{mode}: {r['runs']} runs, kills {r['kills']:.2f}, t_end {r['t_end']:.1f} s")
        print(f"  resolved {r['resolved']:.0%}, home {r['home']:.0%}, food {r['food']:.0%}, "
              f"two attacks or more {r['two_attacks']:.0%} (need 90%)")
        print(f"  attack starts from a closed ring {r['closed_ring']:.0%} (need 80%), median "
              f"gap {r['gap_median']:.0f} deg; first attacks in open water "
              f"{r['open_water']:.0%} (need 80%)")
        print(f"  escapes by side {r['escapes']}; closest prey {r['min_prey']:.3f} m (0.1), "
              f"predators {r['min_pred']:.3f} m (0.2)")
        print(f"  trap {r['trap']:.1f} pred-s, re-chase {r['rechase']:.1f} pred-s a run")
    return 0


if __name__ == "__main__":
    sys.exit(main())
