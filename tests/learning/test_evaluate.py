"""Evaluation: the statistics against closed forms and the engine's own runs."""

from __future__ import annotations

import math

import numpy as np
import pytest

from baitball.envs.core import build_config
from baitball.envs.observations import ObsSpec
from baitball.recorder import simulate

# torch (through baitball.learning.evaluate and .policy) is imported inside the tests, so
# collecting the suite does not load it

from learnhelpers import SMALL


def still(team):
    """A policy that commands zero velocity (its last layer all zeros)."""
    import torch

    from baitball.learning.policy import Policy, mlp, policy_meta
    spec = ObsSpec()
    net = mlp(spec.dim, [4], 2)
    with torch.no_grad():
        net[-1].weight.zero_()
        net[-1].bias.zero_()
    return Policy(net, {**policy_meta("duel", team, spec), "obs_dim": spec.dim,
                        "hidden": [4], "activation": "tanh", "squash": "clip",
                        "action": "absolute"})


def test_mean_ci_is_students_t():
    from baitball.learning.evaluate import mean_ci
    r = mean_ci([1, 2, 3, 4])
    half = 3.182446305284263 * math.sqrt(5 / 3) / 2   # t(0.975, 3) * s / sqrt(n)
    assert r["mean"] == 2.5 and r["n"] == 4
    assert r["lo"] == pytest.approx(2.5 - half) and r["hi"] == pytest.approx(2.5 + half)
    assert math.isnan(mean_ci([3])["lo"])


def test_paper_row_is_the_engine_runs():
    from baitball.learning.evaluate import evaluate, table
    cfg = build_config(None, SMALL)
    rep = evaluate(cfg, still("prey"), episodes=3, first_seed=4)
    runs = simulate(cfg, [4, 5, 6], record=False)
    assert rep["results"]["paper"]["kills"]["mean"] == np.mean([r.summary["killed"] for r in runs])
    assert rep["results"]["paper"]["t_end"]["mean"] == pytest.approx(
        np.mean([r.summary["t_end"] for r in runs]))
    assert rep["seeds"] == [4, 5, 6] and set(rep["results"]) == {"learned", "paper", "random"}
    # time in play by hand: each prey to its kill, its escape or the end
    s = runs[0].summary
    times = list(s["kill_times"]) + list(s["escape_times"]) + [s["t_end"]] * s["alive"]
    assert rep["episodes"]["paper"][0]["in_play"] == pytest.approx(sum(times) / 6)
    # fed: an episode ending with prey at the food, its mean their share
    fed = [r.summary["at_food"] > 0 for r in runs]
    assert rep["results"]["paper"]["fed"]["mean"] == pytest.approx(np.mean(fed))
    assert "learned" in table(rep)


def test_random_actions_are_seeded():
    from baitball.learning.evaluate import evaluate
    cfg = build_config(None, SMALL)
    a = evaluate(cfg, still("predators"), episodes=2, which=("random",))
    b = evaluate(cfg, still("predators"), episodes=2, which=("random",))
    assert a["episodes"] == b["episodes"]


def test_a_shared_policy_flies_both_teams():
    """Zero commands for everyone in point-mass: nobody moves, nobody is killed."""
    from baitball.learning.evaluate import pilot_for, run_episodes
    cfg = build_config(None, SMALL)
    runs = simulate(cfg, [0], pilot=pilot_for(cfg, still("all")))
    tr = runs[0].trajectory
    assert np.array_equal(tr["prey_pos"][0], tr["prey_pos"][-1])
    assert np.array_equal(tr["pred_pos"][0], tr["pred_pos"][-1])
    assert run_episodes(cfg, [0], pilot_for(cfg, still("all")))[0]["kills"] == 0
