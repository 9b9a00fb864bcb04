"""The learned policies beyond the scenario they were trained in: docs/learning.md's tables.

    python scripts/learned_scenarios.py [--task hunt|evade] [--episodes 50]

A shipped policy (``hunt``: the pod's decisions; ``evade``: the school), learned on the
paper scenario, against the paper's own team in other scenarios, on the held-out seeds
1000..1000+K-1 of each: its task's figures of merit with 95% intervals, and a one-sided
paired t on the same seeds for each (the pod kills more a minute; the school kills
fewer and spends more prey-seconds at the food), Holm-adjusted over every comparison of
the table. No scenario here but the first was seen by the training or by the choice of
its checkpoint.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from scipy import stats

from baitball.config import load_config
from baitball.learning.evaluate import evaluate
from baitball.learning.policy import Policy

sys.path.insert(0, str(Path(__file__).resolve().parent))
from dt_convergence import holm  # noqa: E402

#: name: (preset, overrides)
SCENARIOS = {
    "paper (trained on)": ("paper", []),
    "point-mass vehicles": ("paper", ["sim.mode=point-mass"]),
    "the paper's tracking law": ("paper", ["controller.kind=paper"]),
    "32 prey": ("paper", ["prey.count=32"]),
    "8 predators": ("paper", ["predators.count=8"]),
    "prey links losing 30%": ("paper", ["prey.links.loss=0.3"]),
    "moving food (drift)": ("drift", []),
    "obstacles (reef)": ("reef", []),
}
#: Each task's figures: (key, the side the learned team must be on, its heading, digits)
FIGURES = {"hunt": (("kill_rate", "greater", "kills a minute", 2),),
           "evade": (("kills", "less", "kills", 2),
                     ("food_time", "greater", "prey-s at the food", 0))}
#: What is shown beside them, means only
BESIDE = {"hunt": (("kills", 2), ("t_end", 1)), "evade": (("escapes", 2), ("fed", 2))}


def cell(r: dict, digits: int) -> str:
    return f"{r['mean']:.{digits}f} [{r['lo']:.{digits}f}, {r['hi']:.{digits}f}]"


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--task", choices=list(FIGURES), default="hunt")
    ap.add_argument("--episodes", type=int, default=50)
    args = ap.parse_args()
    policy = Policy.load(args.task)
    rows, pvalues = [], []
    for name, (preset, sets) in SCENARIOS.items():
        rep = evaluate(load_config(preset, None, sets), policy, episodes=args.episodes,
                       which=("learned", "paper"))
        for key, side, _, _ in FIGURES[args.task]:
            p = stats.ttest_rel([e[key] for e in rep["episodes"]["learned"]],
                                [e[key] for e in rep["episodes"]["paper"]],
                                alternative=side).pvalue
            pvalues.append(float(p))
        rows.append((name, rep["results"]))
        print(f"{name}: done", file=sys.stderr, flush=True)
    adjusted = iter(holm(pvalues))
    figures, beside = FIGURES[args.task], BESIDE[args.task]
    print(f"Held-out seeds {rep['seeds'][0]}-{rep['seeds'][-1]} of each scenario; mean [95% "
          f"interval] over the episodes; p: one-sided paired t, Holm-adjusted over the "
          f"{len(pvalues)} comparisons.\n")
    heads = [f"{h}, {who}" for _, _, h, _ in figures for who in ("paper's", "learned")]
    heads += [f"{k}, {who}" for k, _ in beside for who in ("paper's", "learned")]
    heads += [f"p {h}" for _, _, h, _ in figures]
    print("| scenario | " + " | ".join(heads) + " |")
    print("|---" * (len(heads) + 1) + "|")
    for name, res in rows:
        cells = [cell(res[who][k], d) for k, _, _, d in figures for who in ("paper", "learned")]
        cells += [f"{res[who][k]['mean']:.{d}f}" for k, d in beside
                  for who in ("paper", "learned")]
        cells += [f"{next(adjusted):.2g}" for _ in figures]
        print(f"| {name} | " + " | ".join(cells) + " |")


if __name__ == "__main__":
    main()
