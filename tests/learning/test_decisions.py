"""A team's decisions: their space, and a policy that flies with them wherever it flies."""

from __future__ import annotations

import numpy as np
import pytest

from baitball.config import load_config
from baitball.learning import decisions as d

from learnhelpers import SMALL

PRED = "predators"


def test_the_papers_values_lie_inside_the_space_and_round_trip():
    cfg = load_config("paper")
    mine = d.current(cfg, PRED)
    assert set(mine) == set(d.space(PRED)) and d.check(mine, PRED) is mine
    u = d.encode(mine, PRED)
    assert ((u > 0) & (u < 1)).all()
    back = d.decode(u, PRED)
    for k, v in mine.items():
        assert back[k] == pytest.approx(v, abs=1e-12), k


def test_decode_bounds_and_bins():
    n = len(d.space(PRED))
    lo, hi = d.decode(np.full(n, -3.0), PRED), d.decode(np.full(n, 7.0), PRED)
    for k, dec in d.space(PRED).items():
        if dec.choices:  # equal bins: the first below a half, the second above
            assert (lo[k], hi[k]) == (dec.choices[0], dec.choices[-1])
            assert d.decode(np.full(n, 0.49), PRED)[k] == dec.choices[0]
            assert d.decode(np.full(n, 0.51), PRED)[k] == dec.choices[1]
        else:  # clipped to the cube: the bounds
            assert (lo[k], hi[k]) == (dec.low, dec.high)
            assert d.decode(np.full(n, 0.25), PRED)[k] == pytest.approx(
                dec.low + 0.25 * (dec.high - dec.low))


@pytest.mark.parametrize("decisions, team, message", [
    ({"predators.v_max": 2.0}, PRED, "decisions.predators.v_max: not a decision of the "
                                     "predators team"),
    ({"predators.t_hunt": 60.0}, PRED, "decisions.predators.t_hunt: not a decision"),
    ({"predators.t_attack": 99.0}, PRED, "decisions.predators.t_attack: 99.0 is not within"),
    ({"predators.r3": float("nan")}, PRED, "decisions.predators.r3: nan is not within"),
    ({"predators.r3": "1"}, PRED, "decisions.predators.r3: expected a number, got str"),
    ({"predators.after_attack": "flee"}, PRED, "'flee' is not one of chase, encircle-near"),
    ({"predators.r3": 1.0}, "prey", "not a decision of the prey team (known: none)"),
])
def test_check_names_the_decision_and_the_problem(decisions, team, message):
    with pytest.raises(ValueError, match=message.replace("(", r"\(").replace(")", r"\)")):
        d.check(decisions, team)


def test_apply_sets_them_and_nothing_else():
    cfg = load_config("paper")
    assert d.apply(cfg, {}) is cfg
    new = d.apply(cfg, {"predators.after_attack": "encircle-near", "predators.r3": 0.5})
    assert new.predators.after_attack == "encircle-near" and new.predators.r3 == 0.5
    assert new.model_copy(update={"predators": cfg.predators}) == cfg


def _decided(decisions):
    from baitball.envs.core import build_config
    from baitball.learning.policy import Policy, policy_meta
    cfg = build_config(None, SMALL)
    from baitball.envs.observations import ObsSpec
    spec = ObsSpec().for_world(cfg)
    meta = {**policy_meta("hunt", PRED, spec, action="residual", algo="cem"),
            "obs_dim": spec.dim, "decisions": decisions}
    return cfg, Policy.zero(meta)


def test_a_policys_decisions_survive_its_file_and_a_bad_one_is_one_line(tmp_path):
    from baitball.errors import ConfigError
    from baitball.learning.policy import Policy
    _, p = _decided({"predators.r3": 0.5})
    q = Policy.load(p.save(tmp_path / "p.pt"))
    assert q.decisions == {"predators.r3": 0.5} and q.meta == p.meta
    obs = np.random.default_rng(0).normal(size=(5, p.meta["obs_dim"]))
    assert not q.act(obs).any()
    _, bad = _decided({"predators.r3": 0.5})
    bad.meta["decisions"] = {"predators.v_max": 9.0}
    bad.save(tmp_path / "bad.pt")
    with pytest.raises(ConfigError, match=r"^policy .*bad.pt: not a readable baitball policy "
                       r"\(meta.*decisions.predators.v_max: not a decision"):
        Policy.load(tmp_path / "bad.pt")


@pytest.mark.slow
def test_a_policy_flies_its_decisions_in_pettingzoo_and_in_baitball_run():
    # reference: the paper's behaviour (no pilot) in the configuration with the decisions
    # set by hand; the decisions change the flight (lambda^p scales the pod's v^d)
    from baitball.envs import parallel_env
    from baitball.learning.evaluate import pilot_for
    from baitball.recorder import simulate

    cfg, policy = _decided({"predators.lambda": 2.5, "predators.t_lead": 3.0})
    by_hand = cfg.model_copy(update={"predators": cfg.predators.model_copy(
        update={"lambda_": 2.5, "t_lead": 3.0})})
    ref = simulate(by_hand, [3])[0].trajectory["pred_pos"]
    paper = simulate(cfg, [3])[0].trajectory["pred_pos"]
    assert np.abs(ref - paper).max() > 0.1
    flown = policy.configure(cfg)
    run = simulate(flown, [3], pilot=pilot_for(flown, policy))[0].trajectory["pred_pos"]
    np.testing.assert_array_equal(run, ref)
    env = parallel_env(cfg, **policy.env_options())
    assert env.cfg == flown
    obs, _ = env.reset(seed=3)
    N, steps = cfg.prey.count, 0
    while env.agents and steps < 60:
        act = policy.act(np.stack([obs[a] for a in env.agents]))
        obs, *_ = env.step(dict(zip(env.agents, act)))
        steps += 1
        np.testing.assert_array_equal(env.core.st.pos[0, N:], ref[steps])
    assert steps == 60
