"""The results table of docs/learning.md, from the policies shipped with the package.

    python scripts/learning.py [--episodes 100]

For each shipped policy (``hunt``, ``evade``, ``duel``): ``baitball evaluate``'s three
rows (the learned policy, the paper's, random actions) on seeds 0..K-1 of the paper
scenario, printed as a Markdown table with means and 95% intervals, and the learning
curves of the trainings that made them (the ``<task>.curve.csv`` shipped beside each) as
docs/img/learning_curves.png.
"""

from __future__ import annotations

import argparse
import csv
import json
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from baitball.config import load_config  # noqa: E402
from baitball.learning.evaluate import evaluate  # noqa: E402
from baitball.learning.policy import SHIPPED, Policy, shipped  # noqa: E402

ROOT = Path(__file__).resolve().parent.parent
STATS = ("kills", "escapes", "survivors", "t_end", "in_play")


def cell(r: dict, digits: int = 2) -> str:
    return f"{r['mean']:.{digits}f} [{r['lo']:.{digits}f}, {r['hi']:.{digits}f}]"


def table(episodes: int) -> None:
    cfg = load_config("paper")
    print("| task | policy | kills | escapes | survivors | t_end [s] | in play [s] |")
    print("|---|---|---|---|---|---|---|")
    for task in shipped():
        policy = Policy.load(task)
        rep = evaluate(cfg, policy, episodes=episodes)
        for name, res in rep["results"].items():
            print(f"| {task} | {name} | " + " | ".join(cell(res[k], 1 if k in ("t_end", "in_play") else 2)
                                                       for k in STATS) + " |")


def figure() -> None:
    fig, axes = plt.subplots(1, len(shipped()), figsize=(4.2 * len(shipped()), 3.2),
                             squeeze=False)
    for ax, task in zip(axes[0], shipped()):
        with open(SHIPPED / f"{task}.curve.csv") as f:
            rows = list(csv.DictReader(f))
        meta = json.loads((SHIPPED / f"{task}.train.json").read_text())
        steps = [int(r["steps"]) / 1e6 for r in rows]
        for key in ("kills", "escapes", "survivors"):
            ax.plot(steps, [float(r[key]) for r in rows], marker=".", label=key)
        if "in_play" in rows[0]:
            right = ax.twinx()
            right.plot(steps, [float(r["in_play"]) for r in rows], "k--", lw=1,
                       label="in play [s]")
            right.set_ylabel("mean time a prey is in play [s]", fontsize=8)
            right.legend(fontsize=8, loc="lower right")
        ax.set_title(f"{task}: {meta['interface']} PPO, {meta['action']}, seed {meta['seed']}",
                     fontsize=9)
        ax.set_xlabel("training steps [millions]")
        ax.set_ylabel(f"mean over {meta['eval_episodes']} evaluation episodes")
        ax.grid(alpha=0.3)
    axes[0][0].legend(fontsize=8)
    fig.tight_layout()
    out = ROOT / "docs" / "img" / "learning_curves.png"
    fig.savefig(out, dpi=110)
    print(f"-> {out.relative_to(ROOT)}")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--episodes", type=int, default=100)
    ap.add_argument("--figure-only", action="store_true", help="the figure, not the table")
    args = ap.parse_args()
    if not args.figure_only:
        table(args.episodes)
    figure()


if __name__ == "__main__":
    main()
