"""A pod of ten round a school of 100, end to end: its tight ring grows to clear the
school, as far as the pod holds a ring, and its predators no longer kill before the
first attack (docs/model.md §5.6, "the ring's radius clears the school")."""

from __future__ import annotations

import pytest

from baitball.config import load_config
from baitball.models.predators import ring_hold
from baitball.recorder import simulate

SEEDS = list(range(5))
#: the grid's cell of ten predators, 100 prey, the food NE (examples/sweeps/story-grid.yaml)
CELL = ["sim.mode=unicycle", "predators.count=10", "prey.count=100", "prey.start.cols=null",
        "predators.start.cols=null", "food.position=[5.657, 5.657]",
        "predators.start.center=[-6, -6]", "prey.start.center=[-5.5, 5.5]"]


def _runs(*extra):
    cfg = load_config("paper", overrides=CELL + list(extra))
    return cfg, [r.summary for r in simulate(cfg, SEEDS, record=False)]


@pytest.mark.slow
def test_the_ring_clears_a_school_of_100_and_kills_none_before_the_first_attack():
    cfg, runs = _runs()
    hold = ring_hold(cfg.predators.count, cfg.prey.r_d)
    firsts = [s["attack_starts"][0] for s in runs]
    # the school reaches 3.3-3.6 m at the food: past r2 = 2.5 m, within the 6.4 m ten hold
    assert all(cfg.predators.r2 < a["ring_radius"] <= hold for a in firsts)
    assert not any(s["story"]["kill_before_attack"] for s in runs)
    # the paper's fixed radius leaves the ring among the prey: 73% of the cell's runs
    # (seeds 0-29) kill before the first attack
    _, fixed = _runs("predators.ring_clear=null")
    assert all(s["attack_starts"][0]["ring_radius"] == cfg.predators.r2 for s in fixed)
    assert sum(s["story"]["kill_before_attack"] for s in fixed) >= 2
