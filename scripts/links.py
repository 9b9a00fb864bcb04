"""The loss and delay curves of docs/model.md §9: the school's food-estimate error and the
pod's kill ratio against the message loss and the delay of each network.

The ``paper`` preset (point-mass by default) over seeds 0..N-1 for each loss (delay 0)
and each fixed delay (loss 0), of the prey's network and of the pod's on its own; one
markdown row each: the network's food-estimate error averaged over the first
``T_FORAGE`` seconds (the school foraging, before the pod's ring closes: later the error
follows who is alive and where, not the links), the kill ratio of the whole run, each
with its standard error over the runs, and the end time.

The school's delays are measured twice: with the paper's still food, and with the
``drift`` preset's moving food (the same scenario, the food circling the arena).

Usage: ``python scripts/links.py [--seeds 50] [--mode point-mass]``.
"""

from __future__ import annotations

import argparse

import numpy as np

from baitball.config import load_config
from baitball.recorder import simulate

LOSSES = (0.0, 0.25, 0.5, 0.75, 0.9, 1.0)
DELAYS = (0, 2, 5, 10, 20)
#: Seconds over which the food-estimate error is averaged
T_FORAGE = 30.0


def row(net: str, key: str, value, seeds: int, mode: str, preset: str = "paper") -> str:
    over = [f"sim.mode={mode}", f"{net}.links.{key}={value}"]
    cfg = load_config(preset, overrides=over)
    runs = simulate(cfg, list(range(seeds)), record=False)
    early = simulate(load_config(preset, overrides=over + [f"sim.t_max={T_FORAGE}"]),
                     list(range(seeds)), record=False)
    err = np.array([r.summary["food_estimate_error"]["mean"] for r in early])
    kill = np.array([r.summary["killed"] / cfg.prey.count for r in runs])
    t = np.array([r.summary["t_end"] for r in runs])
    se = lambda a: a.std(ddof=1) / np.sqrt(len(a))  # noqa: E731
    food = "" if preset == "paper" else f" ({preset}: moving food)"
    return (f"| {net} | {key} {value}{food} | {err.mean():.3f} ± {se(err):.3f} | "
            f"{kill.mean():.3f} ± {se(kill):.3f} | {t.mean():.1f} |")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", type=int, default=50)
    ap.add_argument("--mode", default="point-mass")
    args = ap.parse_args()
    print(f"| network | link | food-estimate error over the first {T_FORAGE:g} s [m] | "
          "kill ratio | t_end [s] |")
    print("|---|---|---|---|---|")
    for net in ("prey", "predators"):
        for loss in LOSSES:
            print(row(net, "loss", loss, args.seeds, args.mode), flush=True)
        for delay in DELAYS[1:]:
            print(row(net, "delay", delay, args.seeds, args.mode), flush=True)
    # the school's delays with a moving food, where a stale estimate lags the target
    for delay in DELAYS:
        print(row("prey", "delay", delay, args.seeds, args.mode, "drift"), flush=True)


if __name__ == "__main__":
    main()
