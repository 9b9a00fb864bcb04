"""The cross-entropy method over decisions: its update by hand, its search on a known
optimum, and ``train(algo="cem")`` end to end."""

from __future__ import annotations

import csv

import numpy as np
import pytest

from baitball.learning import cem

from learnhelpers import SMALL

#: small episodes long enough to kill in: 40 s, the pod starting near the school
HUNT = {**SMALL, "sim.t_max": 40.0, "predators.start.center": [-2.0, -6.0]}


def test_update_by_hand():
    mean, std = np.array([0.5, 0.5]), np.array([0.2, 0.2])
    cands = np.array([[0.0, 0.0], [1.0, 0.2], [0.6, 0.4], [0.2, 0.8]])
    scores = [1.0, 3.0, 2.0, 2.0]  # elite 2: rows 1 and 2 (a tie goes to the first drawn)
    m, s = cem.update(mean, std, cands, scores, elite=2, smoothing=0.5, sigma_min=0.01)
    best = cands[[1, 2]]
    np.testing.assert_allclose(m, 0.5 * mean + 0.5 * best.mean(0))
    np.testing.assert_allclose(s, 0.5 * std + 0.5 * best.std(0))
    _, s = cem.update(mean, std, cands, scores, elite=1, smoothing=1.0, sigma_min=0.05)
    np.testing.assert_array_equal(s, [0.05, 0.05])  # one elite has no spread: the floor


def test_draw_leads_with_the_mean_and_stays_in_the_cube():
    rng = np.random.default_rng(0)
    x = cem.draw(rng, np.array([0.1, 0.9, 0.5]), np.full(3, 0.5), 50)
    assert x.shape == (50, 3) and (x[0] == [0.1, 0.9, 0.5]).all()
    assert (x >= 0).all() and (x <= 1).all() and ((x == 0) | (x == 1)).any()
    y = cem.draw(np.random.default_rng(0), np.array([0.1, 0.9, 0.5]), np.full(3, 0.5), 50)
    np.testing.assert_array_equal(x, y)


def test_the_search_finds_a_known_optimum():
    # a noisy concave score with its maximum at u*: the mean ends within 0.03 of it
    rng = np.random.default_rng(1)
    target = np.array([0.15, 0.8, 0.5, 0.95, 0.3])
    mean, std = np.full(5, 0.5), np.full(5, 0.2)
    for _ in range(40):
        x = cem.draw(rng, mean, std, 12)
        scores = -((x - target) ** 2).sum(1) + 0.001 * rng.standard_normal(12)
        mean, std = cem.update(mean, std, x, scores, 3, 0.7, 0.02)
    assert np.abs(mean - target).max() < 0.03


def _curve(path):
    with open(path / "curve.csv") as f:
        return list(csv.DictReader(f))


@pytest.fixture(scope="module")
def trained(tmp_path_factory):
    from baitball.learning.train import train
    runs = []
    for name in ("a", "b"):
        out = tmp_path_factory.mktemp(name) / "t"
        train("hunt", out, steps=20000, algo="cem", episodes=2, overrides=HUNT,
              eval_every=1, eval_episodes=3, population=4, elite=2, sigma=0.3)
        runs.append(out)
    return runs


@pytest.mark.slow
def test_train_cem_is_repeatable_and_its_start_is_the_papers_pod(trained):
    from baitball.envs.core import build_config
    from baitball.learning.evaluate import run_episodes
    from baitball.learning.train import EVAL_SEED

    a, b = (_curve(p) for p in trained)
    assert len(a) >= 2 and [{k: v for k, v in r.items() if k != "wall_s"} for r in a] == \
        [{k: v for k, v in r.items() if k != "wall_s"} for r in b]
    # the first evaluation flies the configuration's own decisions: the paper's pod
    paper = run_episodes(build_config(None, HUNT), range(EVAL_SEED, EVAL_SEED + 3))
    assert float(a[0]["steps"]) == 0 and len({r["kill_rate"] for r in a}) > 1
    assert float(a[0]["kill_rate"]) == pytest.approx(np.mean([e["kill_rate"] for e in paper]))


@pytest.mark.slow
def test_train_cem_writes_a_policy_whose_evaluation_is_the_curves(trained):
    import json

    from baitball.envs.core import build_config
    from baitball.learning.evaluate import evaluate
    from baitball.learning.policy import Policy
    from baitball.learning.train import EVAL_SEED

    out = trained[0]
    rows = _curve(out)
    best = max(range(len(rows)), key=lambda i: (float(rows[i]["kill_rate"]), i))
    policy = Policy.load(out)
    assert policy.meta["algo"] == "cem" and policy.meta["steps"] == int(rows[best]["steps"])
    assert set(policy.decisions) == set(cem.decisions.space("predators"))
    rep = evaluate(build_config(None, HUNT), policy, episodes=3, first_seed=EVAL_SEED,
                   which=("learned",))
    assert rep["results"]["learned"]["kill_rate"]["mean"] == pytest.approx(
        float(rows[best]["kill_rate"]))
    meta = json.loads((out / "train.json").read_text())
    assert meta["algo"] == "cem" and meta["cem"]["population"] == 4


@pytest.mark.parametrize("kwargs, message", [
    ({"task": "hunt", "action": "absolute"}, "action: cem learns decisions under residual"),
    ({"task": "evade"}, "the evade task's learners have none"),
    ({"task": "hunt", "learning_rate": 1e-3}, "learning_rate: not a CEM setting"),
])
def test_train_cem_refuses(tmp_path, kwargs, message):
    from baitball.learning.train import train
    with pytest.raises(ValueError, match=message):
        train(out=tmp_path / "t", steps=100, algo="cem", overrides=SMALL, **kwargs)
    assert not (tmp_path / "t").exists()


@pytest.mark.slow
def test_a_resumed_search_is_the_search_never_stopped(tmp_path, trained):
    from baitball.learning.train import train
    whole = _curve(trained[0])
    # the first training's directory as it was after its first generation
    part = tmp_path / "part"
    train("hunt", part, steps=1, algo="cem", episodes=2, overrides=HUNT, eval_every=1,
          eval_episodes=3, population=4, elite=2, sigma=0.3)
    assert len(_curve(part)) == 2
    train("hunt", part, steps=20000, resume=True)
    strip = [{k: v for k, v in r.items() if k != "wall_s"} for r in whole]
    assert [{k: v for k, v in r.items() if k != "wall_s"} for r in _curve(part)] == strip
