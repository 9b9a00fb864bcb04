"""The learned pod beyond the scenario it was trained in: docs/learning.md's table.

    python scripts/pod_scenarios.py [--episodes 50]

The shipped ``hunt`` policy (its decisions, learned on the paper scenario) against the
paper's pod in other scenarios, on the held-out seeds 1000..1000+K-1 of each: kills a
minute with 95% intervals, and a one-sided paired t on the same seeds (the learned pod
kills more a minute), Holm-adjusted over the scenarios. No scenario here was seen by
the training or by the choice of its checkpoint.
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


def cell(r: dict) -> str:
    return f"{r['mean']:.2f} [{r['lo']:.2f}, {r['hi']:.2f}]"


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--episodes", type=int, default=50)
    args = ap.parse_args()
    policy = Policy.load("hunt")
    rows = []
    for name, (preset, sets) in SCENARIOS.items():
        rep = evaluate(load_config(preset, None, sets), policy, episodes=args.episodes,
                       which=("learned", "paper"))
        eps, res = rep["episodes"], rep["results"]
        p = stats.ttest_rel([e["kill_rate"] for e in eps["learned"]],
                            [e["kill_rate"] for e in eps["paper"]],
                            alternative="greater").pvalue
        rows.append((name, res, float(p)))
        print(f"{name}: done", file=sys.stderr, flush=True)
    seeds = f"{rep['seeds'][0]}-{rep['seeds'][-1]}"
    print(f"Held-out seeds {seeds} of each scenario; mean [95% interval] over the episodes; "
          f"p: one-sided paired t, Holm-adjusted over the {len(rows)} scenarios.\n")
    print("| scenario | kills a minute, paper's pod | learned pod | kills, paper's | "
          "learned | t_end [s], paper's | learned | p, Holm-adjusted |")
    print("|---|---|---|---|---|---|---|---|")
    for (name, res, _), adj in zip(rows, holm([r[2] for r in rows])):
        print(f"| {name} | {cell(res['paper']['kill_rate'])} | "
              f"{cell(res['learned']['kill_rate'])} | {res['paper']['kills']['mean']:.2f} | "
              f"{res['learned']['kills']['mean']:.2f} | {res['paper']['t_end']['mean']:.1f} | "
              f"{res['learned']['t_end']['mean']:.1f} | {adj:.2g} |")


if __name__ == "__main__":
    main()
