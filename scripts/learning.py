"""The results table of docs/learning.md, from the policies shipped with the package.

    python scripts/learning.py [--episodes 100]

For each shipped policy (``hunt``, ``evade``, ``duel``): ``baitball evaluate``'s three
rows (the learned policy, the paper's, random actions) on the held-out seeds
1000..1000+K-1 of the paper scenario, printed as a Markdown table with means and 95%
intervals (the share of episodes that end with prey at the food with its interval too,
Student's t over the 0/1 outcomes); then the mission's acceptance as paired tests on the
same seeds (the learned school kills fewer and spends more prey-seconds at the food,
the learned pod kills more a minute: one-sided paired t over the episodes' differences,
Holm-adjusted over the three comparisons); and the learning
curves of the trainings that made them (the ``<task>.curve.csv`` shipped beside each) as
docs/img/learning_curves.png.
"""

from __future__ import annotations

import argparse
import csv
import json
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from baitball.config import load_config  # noqa: E402
from baitball.learning.evaluate import evaluate  # noqa: E402
from baitball.learning.policy import SHIPPED, Policy, shipped  # noqa: E402

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "scripts"))
from dt_convergence import holm  # noqa: E402

#: The acceptance's comparisons: (task, figure, the side the learned policy must be on)
ACCEPTANCE = (("evade", "kills", "less"), ("evade", "food_time", "greater"),
              ("hunt", "kill_rate", "greater"))
STATS = ("kills", "escapes", "survivors", "at_food", "food_time", "kill_rate", "t_end")
DIGITS = {"food_time": 0, "t_end": 1}


def cell(r: dict, digits: int = 2) -> str:
    return f"{r['mean']:.{digits}f} [{r['lo']:.{digits}f}, {r['hi']:.{digits}f}]"


def table(episodes: int) -> None:
    cfg = load_config("paper")
    reports = {}
    print("| task | policy | kills | escapes | survivors | at the food at the end | "
          "prey-s at the food | kills a minute | t_end [s] | episodes ending with prey at "
          "the food [%] |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    for task in shipped():
        policy = Policy.load(task)
        rep = reports[task] = evaluate(cfg, policy, episodes=episodes)
        for name, res in rep["results"].items():
            share = {k: 100.0 * v for k, v in res["fed"].items()}  # a share in percent
            print(f"| {task} | {name} | " + " | ".join(cell(res[k], DIGITS.get(k, 2))
                                                       for k in STATS)
                  + f" | {cell(share, 0)} |")


    acceptance(reports)


def acceptance(reports: dict) -> None:
    """The paired tests of :data:`ACCEPTANCE`, Holm-adjusted, and the school's share."""
    from scipy import stats

    rows = []
    for task, key, side in ACCEPTANCE:
        eps = reports[task]["episodes"]
        learned = [e[key] for e in eps["learned"]]
        paper = [e[key] for e in eps["paper"]]
        p = stats.ttest_rel(learned, paper, alternative=side).pvalue
        rows.append((task, key, side, sum(learned) / len(learned) - sum(paper) / len(paper),
                     float(p) if p == p else 1.0))  # no spread (all equal): no evidence
    print("\n| task | figure | learned against the paper's | mean paired difference | "
          "p (one-sided) | p, Holm-adjusted over the three |\n|---|---|---|---|---|---|")
    for (task, key, side, d, p), adj in zip(rows, holm([r[-1] for r in rows])):
        print(f"| {task} | {key} | {side} | {d:+.2f} | {p:.2g} | {adj:.2g} |")
    fed = reports["evade"]["results"]["learned"]["fed"]["mean"]
    print(f"\nthe learned school ends {100 * fed:.0f}% of the episodes with prey at the food "
          "(the acceptance: at least 50%)")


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
        # the team's figure of merit beside (older curves: the time in play)
        key, label = (("kill_rate", "kills a minute") if task == "hunt"
                      else ("food_time", "prey-s at the food") if "food_time" in rows[0]
                      else ("in_play", "mean time a prey is in play [s]"))
        right = ax.twinx()
        right.plot(steps, [float(r[key]) for r in rows], "k--", lw=1, label=label)
        right.set_ylabel(label, fontsize=8)
        right.legend(fontsize=8, loc="lower right")
        how = ("the cross-entropy method over its decisions" if meta["algo"] == "cem"
               else f"{meta['interface']} PPO, {meta['action']}")
        ax.set_title(f"{task}: {how}, seed {meta['seed']}", fontsize=9)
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
