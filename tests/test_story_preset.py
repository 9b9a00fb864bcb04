"""The paper preset's story over seeds, end to end: the trap drives outliers back, both
fates happen, and a hunt that is over kills no more (docs/model.md §4.7, §5.5)."""

from __future__ import annotations

import numpy as np
import pytest

from baitball.config import load_config
from baitball.recorder import simulate

SEEDS = list(range(20))


@pytest.fixture(scope="module", params=["unicycle", "point-mass"])
def runs(request):
    cfg = load_config("paper", overrides=[f"sim.mode={request.param}"])
    return cfg, simulate(cfg, SEEDS, record=True)


@pytest.mark.slow
def test_most_traps_end_with_the_outlier_back(runs):
    # 60% / 60% over seeds 0-99 (unicycle / point-mass); 17-20% before the trapper came
    # round its outlier and drove it
    _, rs = runs
    traps = sum(r.summary["story"]["traps"] for r in rs)
    back = sum(r.summary["story"]["trap_returns"] for r in rs)
    assert traps >= 2 * len(rs) and back >= 0.45 * traps


@pytest.mark.slow
def test_both_fates_in_most_runs(runs):
    # 79% / 98% over seeds 0-99; 50% with the hunt at 200 s
    _, rs = runs
    assert np.mean([r.summary["story"]["both_fates"] for r in rs]) >= 0.6


@pytest.mark.slow
def test_no_kill_once_the_hunt_is_over(runs):
    # the pod going home brakes for the prey in play: they are survivors
    cfg, rs = runs
    for r in rs:
        kt = r.trajectory["kill_time"]
        assert not (kt[np.isfinite(kt)] > cfg.predators.t_hunt).any(), r.seed
