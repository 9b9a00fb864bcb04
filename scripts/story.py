"""The story of the paper preset's hunt over seeds, against the hunt's acceptance
figures (summary.json's "story"): runs resolved, predators home, survivors at the food;
the first ring before the school reaches the food, hunting predators inside the arena;
the full cycle (attack, chase, ring, attack), both fates, no kill before the first
attack; attack starts from a closed ring (largest gap <= 1.5 x 360/P), first attacks in
open water; the closest pairs, predators to escaped prey, the top speeds.

    python scripts/story.py [--seeds 100] [--mode unicycle] [--set key=value ...]

With ``--grid examples/sweeps/story-grid.yaml`` (and any ``--set``) it runs every cell
of the grid of scenarios instead (counts x the food's quadrant x modes, the file's seeds a cell) and
prints a markdown table of each cell's figures against the acceptance that holds in
every cell: every run resolved, attack starts from a closed ring and first attacks in
open water at 80% or more, no prey pair under 0.1 m, no predator pair under 0.2 m, no
predator within r_kill of an escaped prey, no speed over v_max, no hunting predator
outside the arena; and two of the preset's figures for the record, the runs with no kill
before the first attack and the traps that end with the outlier back.

With ``--reach FILE`` it prints, for each of the grid file's food positions, whether a
first attack in open water is within the pod's reach at all (:func:`reach`, no run
needed): the school flying straight to the food and the pod straight at it, each at its
command speed ``v_max / u1_margin``.
"""

from __future__ import annotations

import argparse
import itertools
import sys
from pathlib import Path
from collections import Counter

import numpy as np

from baitball.config import load_config, read_mapping
from baitball.metrics import SIDES
from baitball.models.events import food_reach
from baitball.recorder import simulate
from baitball.world import start_positions


def story(cfg, seeds: list[int]) -> dict:
    runs = [r.summary for r in simulate(cfg, seeds, record=False)]
    starts = [a for s in runs for a in s["attack_starts"]]
    firsts = [s["attack_starts"][0] for s in runs if s["attack_starts"]]
    P = cfg.predators.count
    sides = Counter()
    for s in runs:
        sides.update(s["escapes_by_side"])
    share = lambda xs: float(np.mean(xs)) if len(xs) else float("nan")
    st = [s["story"] for s in runs]
    least = lambda key: min((s[key] if s[key] is not None else np.inf)
                            for s in runs + st if key in s)
    return {
        "runs": len(runs),
        "resolved": share([s["end_reason"] == "resolved" for s in runs]),
        "home": share([s["max_home_error"] <= cfg.sim.home_tol for s in runs]),
        "food": share([s["max_food_error"] <= food_reach(len(s["food_errors"]), cfg.prey.r,
                                                         cfg.sim.food_tol) for s in runs]),
        "ring_before_food": share([s["ring_before_food"] for s in st]),
        "full_cycle": share([s["full_cycle"] for s in st]),
        "both_fates": share([s["both_fates"] for s in st]),
        "no_early_kill": share([not s["kill_before_attack"] for s in st]),
        "closed_ring": share([a["ring_gap_deg"] <= 1.5 * 360.0 / P for a in starts]),
        "gap_median": float(np.median([a["ring_gap_deg"] for a in starts])) if starts
        else float("nan"),
        "open_water": share([a["edge_distance"] >= a["ring_radius"] for a in firsts]),
        "outside": max(s["predator_outside_m"] for s in st),
        "escapes": {side: sides[side] for side in SIDES},
        "min_prey": least("min_prey_distance"),
        "min_pred": least("min_predator_distance"),
        "min_escaped": least("min_predator_escaped_distance"),
        "speed": {g: max(s["max_speed_ratio"][g] for s in st) for g in ("prey", "predators")},
        "kills": float(np.mean([s["killed"] for s in runs])),
        "survivors": float(np.mean([s["alive"] + s["escaped"] for s in runs])),
        "t_end": float(np.mean([s["t_end"] for s in runs])),
        "t_ring": float(np.nanmean([s["first_ring_time"] or np.nan for s in st])),
        "t_food": float(np.nanmean([s["school_at_food_time"] or np.nan for s in st])),
        "trap": float(np.mean([s["trap_time"] for s in st])),
        "traps": float(np.mean([s["traps"] for s in st])),
        "returns": sum(s["trap_returns"] for s in st) / max(sum(s["traps"] for s in st), 1),
        "rechase": float(np.mean([s["rechase_time"] for s in st])),
    }


def reach(cfg, step: float = 0.01) -> dict:
    """Whether the pod can come at the school in open water at all (a bound, no run):
    the school's centre flies straight from its start to the food at the prey's command
    speed ``v_s = prey.v_max / u1_margin`` and rests there; each predator flies straight
    at it from its start position at ``v_p = predators.v_max / u1_margin``. The pod
    comes at the school once any predator is within ``r1`` of its centre (where the
    chase hands over to the ring; the ring needs them all, and the first attack a closed
    ring, so it comes later: 7-9 s later in the preset). Open water is an edge distance of the school's centre of at least ``r2`` (the
    acceptance's); along a straight path it is one interval of time, which the school
    starts in. When the pod comes after the school left it for good, the first attack
    cannot be in open water unless the pod drives the school off the food.

    Returns ``t_food`` (the school at the food), ``t_leave`` (it leaves open water; inf
    when the food is in open water), ``t_meet`` (the pod comes at it; on a grid of
    ``step`` s), ``food_edge`` (the food's distance from the edge) and ``open``
    (``t_meet <= t_leave``)."""
    m = cfg.vehicle.u1_margin
    v_s, v_p = cfg.prey.v_max / m, cfg.predators.v_max / m
    s, f = np.array(cfg.prey.start.center, float), np.array(cfg.food.position, float)
    A, r1, r2 = cfg.sim.arena, cfg.predators.r1, cfg.predators.r2
    pods = start_positions(cfg)[1][1]
    t_food = float(np.linalg.norm(f - s) / v_s)
    t = np.arange(0.0, t_food + 2 * A * np.sqrt(2) / v_p + step, step)
    x = s + (f - s) * np.minimum(t / max(t_food, 1e-300), 1.0)[:, None]
    near = (np.linalg.norm(x[:, None] - pods[None], axis=2) <= v_p * t[:, None] + r1).any(1)
    open_ = A - np.abs(x).max(axis=1) >= r2
    t_meet = float(t[near][0]) if near.any() else np.inf
    t_leave = float(t[~open_][0]) if (~open_).any() else np.inf
    return {"t_food": t_food, "t_leave": t_leave, "t_meet": t_meet,
            "food_edge": float(A - np.abs(f).max()), "open": t_meet <= t_leave}


def cell_config(spec: dict, point: dict, quadrant: dict, extra=()):
    """The configuration of a grid file's cell: its base, the grid's point, the quadrant,
    then the ``extra`` overrides (``key=value``)."""
    sets = {**spec["base"].get("set", {}), **point, **quadrant}
    return load_config(spec["base"]["preset"], overrides=[
        f"{k}={'null' if v is None else list(v) if isinstance(v, list) else v}"
        for k, v in sets.items()] + list(extra))


def reaches(path: str) -> int:
    """:func:`reach` for each pod size and food position of the grid file ``path``."""
    spec = read_mapping(Path(path), "grid file")
    print("| P | food | food to the edge [m] | school at the food [s] | leaves open water "
          "[s] | pod comes at it [s] | window [s] |")
    print("|" + "---|" * 7)
    for count in spec["grid"].get("predators.count", [None]):
        for name, sets in spec["quadrants"].items():
            point = {} if count is None else {"predators.count": count}
            cfg = cell_config(spec, point, sets)
            r = reach(cfg)
            print(f"| {cfg.predators.count} | {name} | {r['food_edge']:.2f} | "
                  f"{r['t_food']:.1f} | {r['t_leave']:.1f} | {r['t_meet']:.1f} | "
                  f"{r['t_leave'] - r['t_meet']:.1f} |")
    return 0


def passes(cfg, r) -> dict:
    """The acceptance of every cell of the grid, figure by figure."""
    return {"resolved": r["resolved"] == 1.0, "closed ring": r["closed_ring"] >= 0.8,
            "open water": r["open_water"] >= 0.8, "prey pair": r["min_prey"] >= 0.1,
            "predator pair": r["min_pred"] >= 0.2,
            "to escaped": r["min_escaped"] > cfg.prey.r_kill,
            "speed": max(r["speed"].values()) <= 1.0 + 1e-9, "outside": r["outside"] <= 0.0}


def grid(path: str, modes, seeds: int | None, extra=()) -> int:
    """Every cell of the grid file ``path`` (with the ``extra`` overrides): its table, and
    1 if any cell fails."""
    spec = read_mapping(Path(path), "grid file")
    keys, quadrants = list(spec["grid"]), spec["quadrants"]
    n = seeds or spec["seeds"]
    print(f"{n} seeds a cell (0-{n - 1})\n")
    print("| mode | P | N | food | resolved | closed ring | open water | prey pair [m] | "
          "predator pair [m] | to escaped [m] | speed / v_max | outside [m] | kills | "
          "survivors | t_end [s] | no early kill | traps back | fails |")
    print("|" + "---|" * 18)
    failed = 0
    for values in itertools.product(*spec["grid"].values()):
        point = dict(zip(keys, values))
        if point.get("sim.mode", modes[0]) not in modes:
            continue
        for name, sets in quadrants.items():
            cfg = cell_config(spec, point, sets, extra)
            r = story(cfg, list(range(n)))
            bad = [k for k, ok in passes(cfg, r).items() if not ok]
            failed += bool(bad)
            print(f"| {cfg.sim.mode} | {cfg.predators.count} | {cfg.prey.count} | {name} | "
                  f"{r['resolved']:.0%} | {r['closed_ring']:.0%} | {r['open_water']:.0%} | "
                  f"{r['min_prey']:.3f} | {r['min_pred']:.3f} | {r['min_escaped']:.3f} | "
                  f"{max(r['speed'].values()):.2f} | {r['outside']:.2f} | {r['kills']:.1f} | "
                  f"{r['survivors']:.1f} | {r['t_end']:.0f} | {r['no_early_kill']:.0%} | "
                  f"{r['returns']:.0%} | {', '.join(bad) or '-'} |",
                  flush=True)
    print(f"\n{failed} cells fail")
    return int(failed > 0)


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--seeds", type=int, default=None,
                   help="seeds 0..N-1 (default 100; with --grid, the file's)")
    p.add_argument("--mode", choices=("unicycle", "point-mass", "both"), default="both")
    p.add_argument("--set", action="append", default=[], metavar="KEY=VALUE")
    p.add_argument("--grid", metavar="FILE", help="run the cells of this grid instead")
    p.add_argument("--reach", metavar="FILE", help="the pod's reach of the school in open "
                   "water for each food position of this grid file (no run)")
    a = p.parse_args(argv)
    modes = ("unicycle", "point-mass") if a.mode == "both" else (a.mode,)
    if a.reach:
        return reaches(a.reach)
    if a.grid:
        return grid(a.grid, modes, a.seeds, a.set)
    for mode in modes:
        cfg = load_config("paper", overrides=[f"sim.mode={mode}", *a.set])
        r = story(cfg, list(range(a.seeds or 100)))
        print(f"{mode}: {r['runs']} runs, kills {r['kills']:.2f}, survivors "
              f"{r['survivors']:.2f}, t_end {r['t_end']:.1f} s")
        print(f"  resolved {r['resolved']:.0%}, home {r['home']:.0%}, food {r['food']:.0%}")
        print(f"  first ring before the school at the food {r['ring_before_food']:.0%} (80%; "
              f"ring at {r['t_ring']:.1f} s, school at the food at {r['t_food']:.1f} s); "
              f"a hunting predator outside the arena by up to {r['outside']:.2f} m (0)")
        print(f"  full cycle {r['full_cycle']:.0%} (80%), both fates {r['both_fates']:.0%} "
              f"(50%), no kill before the first attack {r['no_early_kill']:.0%} (95%)")
        print(f"  attack starts from a closed ring {r['closed_ring']:.0%} (80%), median "
              f"gap {r['gap_median']:.0f} deg; first attacks in open water "
              f"{r['open_water']:.0%} (80%)")
        print(f"  closest: prey {r['min_prey']:.3f} m (0.1), predators {r['min_pred']:.3f} m "
              f"(0.2), predator to escaped prey {r['min_escaped']:.3f} m (r_kill "
              f"{cfg.prey.r_kill}); top speed / v_max: prey {r['speed']['prey']:.2f}, "
              f"predators {r['speed']['predators']:.2f} (1)")
        print(f"  escapes by side {r['escapes']}; {r['traps']:.1f} traps a run, "
              f"{r['returns']:.0%} ending with the outlier back, {r['trap']:.1f} pred-s; "
              f"re-chase {r['rechase']:.1f} pred-s a run")
    return 0


if __name__ == "__main__":
    sys.exit(main())
