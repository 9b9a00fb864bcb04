"""A moving food (docs/model.md §7): the prey's diffusion estimate tracks it within the
documented bound, and the survivors end at the food where it is at the end."""

from __future__ import annotations

import numpy as np
import pytest

from baitball.config import load_config
from baitball.models import food as fd
from baitball.recorder import simulate

#: docs/model.md §7: after the first 10 s, the network's mean error stays below this on
#: drift's seeds 0-9 (measured 2.57 m) and on 97 of seeds 0-99; the 3 others reach
#: 4.1-4.5 m, each with one survivor waiting outside the arena, far from the food, until
#: the pod is home
BOUND = 3.3


@pytest.mark.slow
def test_the_network_tracks_the_circling_food_within_the_bound():
    cfg = load_config("drift")
    runs = simulate(cfg, list(range(10)))
    for r in runs:
        tr = r.trajectory
        t, food = tr["t"], tr["food_pos"]
        # the food does circle: radius kept, counter-clockwise at 2 pi / period
        m = cfg.food.motion
        np.testing.assert_allclose(np.hypot(*(food - m.center).T), m.radius, atol=1e-9)
        ang = np.unwrap(np.arctan2(food[:, 1] - m.center[1], food[:, 0] - m.center[0]))
        np.testing.assert_allclose(ang - ang[0], 2 * np.pi * t / m.period, atol=1e-9)
        late = (t >= 10) & tr["prey_alive"].any(axis=1)
        assert tr["food_est_error"][late].max() < BOUND
        # the estimate error is measured against the food where it is
        k = tr["prey_alive"][-1]
        w = tr["prey_food_est"][-1][k]
        if k.any():
            np.testing.assert_allclose(tr["food_est_error"][-1],
                                       np.hypot(*(w - food[-1]).T).mean(), rtol=1e-12)


@pytest.mark.slow
@pytest.mark.parametrize("motion", [
    ["food.motion.kind=circle"],
    ["food.motion.kind=linear", "food.motion.velocity=[-0.02, 0.0]"],
    ["food.motion.kind=waypoints", "food.motion.waypoints=[[0, 6], [0, 0]]",
     "food.motion.loop=false", "food.motion.speed=0.1"],
    ["food.motion.kind=random-walk", "food.motion.sigma=0.1"],
])
def test_the_survivors_end_at_the_food_where_it_ends(motion):
    # a pod of three leaves survivors
    cfg = load_config("drift", overrides=motion + ["predators.count=3",
                                                   "predators.start.cols=3"])
    runs = simulate(cfg, list(range(6)))
    survivors = 0
    for r in runs:
        tr = r.trajectory
        alive = tr["prey_alive"][-1]
        survivors += int(alive.sum())
        if r.summary["end_reason"] == "resolved":
            d = np.hypot(*(tr["prey_pos"][-1][alive] - tr["food_pos"][-1]).T)
            # within food_tol, or a school's radius + r / 2 for a school too large
            R = cfg.prey.r * np.sqrt(alive.sum() * np.sqrt(3) / (2 * np.pi))
            assert (d <= max(cfg.sim.food_tol, R + cfg.prey.r / 2)).all()
        assert np.allclose(r.summary["food"], tr["food_pos"][-1])
    assert survivors > 0
    # a pod of three hunts long, but its hunt ends at t_hunt (docs/model.md §4.7)
    assert all(r.summary["end_reason"] == "resolved" for r in runs)


def test_the_food_path_of_waypoints_is_the_closed_form():
    path = np.array([[0.0, 0.0], [3.0, 0.0], [3.0, 4.0]])
    s_at = np.array([0.0, 3.0, 7.0])
    assert fd.on_path(path, s_at, 1.5) == (1.5, 0.0)
    assert fd.on_path(path, s_at, 5.0) == (3.0, 2.0)
    assert fd.on_path(path, s_at, 9.0) == (3.0, 4.0)   # held at the end
    assert fd.on_path(path, s_at, -1.0) == (0.0, 0.0)
