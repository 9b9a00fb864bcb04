"""Acceptance of the ``paper`` scenario over seeds 0..9 (unicycle mode, the preset)."""

import numpy as np
import pytest

from baitball.config import load_config
from baitball.recorder import simulate


@pytest.fixture(scope="module")
def runs():
    # one batch of ten episodes: bit-identical to ten single runs (tests/test_engine.py)
    return simulate(load_config("paper"), list(range(10)))


def test_every_seed_meets_the_acceptance_figures(runs):
    for run in runs:
        s = run.summary
        assert s["end_reason"] == "resolved", s["seed"]
        # every prey killed, escaped, or a survivor in the arena when the hunt ran out
        assert s["killed"] + s["escaped"] + s["alive"] == 16
        assert s["killed"] >= 1 and s["attacks"] >= 2
        assert s["max_home_error"] <= 0.3
        # within food_tol, or a school's radius + r / 2 for a school too large for it
        n = len(s["food_errors"])
        assert s["max_food_error"] <= max(1.5, np.sqrt(n * np.sqrt(3) / (2 * np.pi)) + 0.5)
        assert s["min_prey_distance"] >= 0.1
        assert s["min_predator_distance"] >= 0.2
        for k, a in run.trajectory.items():
            if a.dtype.kind == "f" and k not in ("kill_time", "escape_time", "cog_est_error"):
                assert not np.isnan(a).any(), k


def test_the_story_of_fig3_happens(runs):
    # chase, a closed ring, attacks by turns, the ring again (or a re-chase when the
    # school got out of reach), predators home
    for run in runs:
        seq = [(a, b) for _, _, a, b in run.summary["transitions"]]
        assert ("S0", "S1") in seq and ("S1", "S3") in seq
        assert ("S3", "S1") in seq or ("S3", "S0") in seq
        assert seq.count(("S1", "S3")) == run.summary["attacks"]
        attackers = [p for _, p, a, b in run.summary["transitions"] if (a, b) == ("S1", "S3")]
        # by turns: consecutive attacks are by different predators
        assert all(x != y for x, y in zip(attackers, attackers[1:]))
        assert run.summary["time_in_state"]["RETURN"] > 0
