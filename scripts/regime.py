"""The regime map of docs/model.md §5.4: where the paper preset sits, and what moves the
balance between the two fates. Over the prey/predator speed ratio (``prey.v_max /
predators.v_max``, by the pod's speed) and the pod's size, the mean share of the school
killed, the mean survivors back at the food, and the share of runs with both fates, over
the same seeds in every cell; the preset's cell is outlined. Prints the table and draws
the map.

    python scripts/regime.py [--seeds 20] [--mode unicycle] [--out docs/img/regime.png]
"""

from __future__ import annotations

import argparse
import sys

import numpy as np
from matplotlib.figure import Figure

from baitball.config import load_config
from baitball.recorder import simulate
from baitball.viz.style import save_figure

#: The pod's speeds (the prey's is the preset's 1 m/s) and sizes of the map
SPEEDS = (1.0, 1.15, 1.3, 1.5, 1.8)
PODS = (3, 4, 6, 8, 10)


def cell(mode: str, v_pred: float, pod: int, seeds: list[int]) -> dict:
    cfg = load_config("paper", overrides=[f"sim.mode={mode}", f"predators.v_max={v_pred}",
                                          f"predators.count={pod}"])
    runs = [r.summary for r in simulate(cfg, seeds, record=False)]
    n = cfg.prey.count
    return {"ratio": cfg.prey.v_max / v_pred,
            "kill_share": float(np.mean([s["killed"] / n for s in runs])),
            "survivors": float(np.mean([s["escaped"] + s["alive"] for s in runs])),
            "both": float(np.mean([s["story"]["both_fates"] for s in runs])),
            "resolved": float(np.mean([s["end_reason"] == "resolved" for s in runs]))}


def draw(cells: dict, mode: str, n_seeds: int, out: str) -> None:
    fig = Figure(figsize=(10.5, 3.6))
    ratios = [1.0 / v for v in SPEEDS]
    panels = (("kill_share", "share of the school killed", "Reds"),
              ("survivors", "survivors at the food", "Blues"),
              ("both", "runs with both fates", "Purples"))
    for k, (key, title, cmap) in enumerate(panels):
        ax = fig.add_subplot(1, 3, k + 1)
        z = np.array([[cells[(v, p)][key] for v in SPEEDS] for p in PODS])
        im = ax.imshow(z, origin="lower", cmap=cmap, aspect="auto")
        for i in range(len(PODS)):
            for j in range(len(SPEEDS)):
                ax.text(j, i, f"{z[i, j]:.2f}" if key != "survivors" else f"{z[i, j]:.1f}",
                        ha="center", va="center", fontsize=7)
        ax.add_patch(_outline(SPEEDS.index(1.3), PODS.index(6)))
        ax.set_xticks(range(len(SPEEDS)), [f"{r:.2f}" for r in ratios], fontsize=7)
        ax.set_yticks(range(len(PODS)), [str(p) for p in PODS], fontsize=7)
        ax.set_xlabel("prey / predator top speed", fontsize=8)
        if k == 0:
            ax.set_ylabel("predators", fontsize=8)
        ax.set_title(title, fontsize=9)
        fig.colorbar(im, ax=ax, shrink=0.8).ax.tick_params(labelsize=6)
    fig.suptitle(f"the paper preset's regimes ({mode}, seeds 0-{n_seeds - 1} a cell; the "
                 "preset outlined)", fontsize=9)
    fig.tight_layout()
    save_figure(fig, out)


def _outline(j: int, i: int):
    from matplotlib.patches import Rectangle

    return Rectangle((j - 0.5, i - 0.5), 1, 1, fill=False, lw=2.0, ec="black")


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--seeds", type=int, default=20)
    p.add_argument("--mode", choices=("unicycle", "point-mass"), default="unicycle")
    p.add_argument("--out", default="docs/img/regime.png")
    a = p.parse_args(argv)
    seeds = list(range(a.seeds))
    print(f"{a.mode}, seeds 0-{a.seeds - 1} a cell\n")
    print("| predators | predator v_max [m/s] | prey / predator speed | killed (share) | "
          "survivors at the food | both fates | resolved |")
    print("|---:|---:|---:|---:|---:|---:|---:|")
    cells = {}
    for pod in PODS:
        for v in SPEEDS:
            c = cells[(v, pod)] = cell(a.mode, v, pod, seeds)
            print(f"| {pod} | {v:g} | {c['ratio']:.2f} | {c['kill_share']:.2f} | "
                  f"{c['survivors']:.1f} | {c['both']:.0%} | {c['resolved']:.0%} |",
                  flush=True)
    draw(cells, a.mode, a.seeds, a.out)
    print(f"\nwrote {a.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
