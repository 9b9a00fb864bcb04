"""The cases of ``baitball bench``: the paper episode, batches, large swarms, the
learning interfaces, the first run's compile and the peers; and the layout of the scale
cases."""

from __future__ import annotations

import math
from dataclasses import dataclass


PAPER_N, PAPER_P = 16, 6
#: Obstacles of the scale case among obstacles (``--quick``: a smaller one)
OBSTACLES, OBSTACLES_QUICK = 200, 20
#: Steps a batch case times, by batch size (``baitball bench`` without --quick).
BATCH_STEPS = {1: 300, 64: 100, 1024: 30}


@dataclass(frozen=True)
class ScaleScenario:
    """Layout of the scale cases: the paper's school density on a larger arena.

    Attributes
    ----------
    spacing : float
        Prey grid spacing [m], the paper's 0.8 (same school density).
    gap : float
        Distance from the school's edge to the predators' grid centre [m]; the paper's
        predators start about 10 m from the school.
    food_gap : float
        Distance from the school's edge to the food [m].
    pred_spacing : float
        Predator grid spacing [m], the paper's 2.0.
    margin : float
        Room between the outermost start position and the arena's edge [m].
    obstacle_size : tuple of float
        Least and largest radius [m] of the obstacles of a case among obstacles (a field
        of ``world.field``, discs and polygons, placed around the teams).
    """

    spacing: float = 0.8
    gap: float = 10.0
    food_gap: float = 6.0
    pred_spacing: float = 2.0
    margin: float = 5.0
    obstacle_size: tuple = (0.5, 1.5)

    def overrides(self, n_prey: int, n_pred: int, mode: str, obstacles: int = 0) -> list[str]:
        """``--set`` items of a scale case: school at the origin, predators to its right,
        food above, the arena the smallest square (at least the paper's) that holds them;
        ``obstacles`` of a seeded field around them."""
        half = self.spacing * (math.ceil(math.sqrt(n_prey)) - 1) / 2
        p_half = self.pred_spacing * (math.ceil(math.sqrt(n_pred)) - 1) / 2
        px = half + self.gap
        arena = max(10.0, px + p_half + self.margin, half + self.food_gap + self.margin)
        return [f"sim.mode={mode}", f"prey.count={n_prey}", f"predators.count={n_pred}",
                "prey.start.center=[0.0, 0.0]", f"prey.start.spacing={self.spacing}",
                "prey.start.cols=null", f"predators.start.center=[{px}, 0.0]",
                f"predators.start.spacing={self.pred_spacing}", "predators.start.cols=null",
                f"food.position=[0.0, {half + self.food_gap}]", f"sim.arena={arena}"] + \
            ([f"world.field.count={obstacles}",
              f"world.field.size=[{self.obstacle_size[0]}, {self.obstacle_size[1]}]"]
             if obstacles else [])


def strategy_sets() -> list[str]:
    """The ``--set`` item of every plug-in strategy (docs/strategies.md), prey first."""
    from typing import get_args

    from ..parameters import PredatorStrategy, PreyStrategy
    return [f"{key}={s}" for key, choice in (("prey.strategy", PreyStrategy),
                                             ("predators.strategy", PredatorStrategy))
            for s in get_args(choice) if s != "paper"]


def plan(quick: bool = False, peers: bool = True, repeats: int = 3,
         strategies_only: bool = False) -> list[dict]:
    """The cases of ``baitball bench`` (``quick``: each small enough for CI;
    ``strategies_only``: the paper episode, point-mass, under each strategy and the
    paper's, nothing else)."""
    r = 1 if quick else repeats
    cases = []
    for mode in ("point-mass",) if strategies_only else ("point-mass", "unicycle"):
        cases.append(dict(case="paper", mode=mode, backend="fast", repeats=r,
                          max_steps=40 if quick else None))
    for item in strategy_sets():  # the paper episode under each plug-in strategy
        cases.append(dict(case="paper", mode="point-mass", backend="fast", repeats=r,
                          max_steps=40 if quick else None, strategy=item))
    if strategies_only:
        if quick:
            for c in cases:
                c["min_s"] = 0.0
        return cases
    for B in ((1, 4, 16) if quick else (1, 64, 1024)):
        for mode in ("point-mass", "unicycle"):
            steps = 5 if quick else BATCH_STEPS[B]
            cases.append(dict(case="batch", mode=mode, backend="fast", batch=B, steps=steps,
                              repeats=r))
    sizes = ((200, 4, 3), (400, 4, 3), (800, 8, 3)) if quick else \
        ((1_000, 10, 50), (10_000, 100, 20), (100_000, 100, 5))
    for n, p, steps in sizes:
        for mode in ("point-mass",) if quick or n > 10_000 else ("point-mass", "unicycle"):
            cases.append(dict(case="scale", mode=mode, backend="sparse", n_prey=n,
                              n_predators=p, steps=steps, repeats=1 if n > 10_000 else r))
            if n == sizes[1][0] and mode == "point-mass":  # beside it, among obstacles
                cases.append(dict(cases[-1], obstacles=OBSTACLES_QUICK if quick
                                  else OBSTACLES))
    for api, B in (("parallel", 1), ("make_vec", 4 if quick else 256)):
        cases.append(dict(case="env", api=api, mode="point-mass", batch=B,
                          steps=5 if quick else (300 if B == 1 else 30), repeats=r))
    if not quick:
        cases.append(dict(case="compile", repeats=1))
    if peers:
        for B in ((1, 4) if quick else (1, 64, 1024)):
            steps = 3 if quick else (100 if B == 1 else 30 if B == 64 else 10)
            cases.append(dict(case="peer", peer="vmas", batch=B, steps=steps, repeats=r,
                              ours_steps=5 if quick else None))
        for api in ("parallel", "aec"):
            cases.append(dict(case="peer", peer="mpe2", api=api, batch=1,
                              steps=5 if quick else 200, repeats=r,
                              ours_steps=5 if quick else None))
    if quick:  # one timed run each
        for c in cases:
            c["min_s"] = 0.0
    return cases
