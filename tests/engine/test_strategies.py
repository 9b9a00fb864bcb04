"""The plug-in strategies in the step (docs/strategies.md): whole episodes of every rule in
both modes, the bookkeeping of a plug-in pod, the noise layout, and the backends."""

from __future__ import annotations

from typing import get_args

import numpy as np
import pytest

from baitball.config import PredatorStrategy, PreyStrategy, load_config
from baitball.engine import Runner, init, step
from baitball.engine.entries import _NO_LISTS
from baitball.engine.kernel import draws
from baitball.engine.params import record
from baitball.models import predators as pm
from baitball.recorder import simulate

PREY = [s for s in get_args(PreyStrategy) if s != "paper"]
PREDATORS = [s for s in get_args(PredatorStrategy) if s != "paper"]
CASES = [("prey.strategy", s) for s in PREY] + [("predators.strategy", s) for s in PREDATORS]


def _cfg(mode, key, value, *extra):
    return load_config("paper", overrides=[f"sim.mode={mode}", f"{key}={value}", *extra])


@pytest.mark.parametrize("mode", ["point-mass", "unicycle"])
@pytest.mark.parametrize("key, value", CASES)
def test_every_strategy_runs_a_whole_episode(mode, key, value):
    cfg = _cfg(mode, key, value)
    N = cfg.prey.count
    eng, st = init(cfg, [0, 1])
    while not st.done.all():
        new = step(eng, st)
        for k in ("pos", "theta", "vel", "vel_cmd", "w", "vg", "xg", "xm"):
            assert np.isfinite(getattr(new, k)).all(), k
        active = new.alive & ~new.escaped
        assert ((~new.alive).sum(1) + new.escaped.sum(1) + active.sum(1) == N).all()
        assert not (~new.alive & new.escaped).any()
        assert (new.alive <= st.alive).all() and (new.escaped >= st.escaped).all()
        speed = np.linalg.norm(new.vel_cmd, axis=-1)
        assert (speed[:, :N] <= cfg.prey.v_max * (1 + 1e-12)).all()
        assert (speed[:, N:] <= cfg.predators.v_max * (1 + 1e-12)).all()
        if key == "predators.strategy":  # S0 or RETURN, never an attack
            assert np.isin(new.mode, (pm.S0, pm.RETURN)).all()
            assert (new.attacks == 0).all() and (new.trap == -1).all()
        st = new
    assert (st.end_reason > 0).all()


@pytest.mark.parametrize("key, value", [("predators.strategy", "pure-pursuit"),
                                        ("prey.strategy", "couzin")])
def test_a_strategy_episode_resolves_with_predators_home(key, value):
    run = simulate(_cfg("point-mass", key, value), [3])[0]
    s = run.summary
    assert s["end_reason"] == "resolved"
    assert s["killed"] + s["escaped"] + s["alive"] == 16
    if key == "predators.strategy":
        assert s["attacks"] == 0 and set(s["time_in_state"]) >= {"S0", "RETURN"}
        assert s["time_in_state"]["S1"] == s["time_in_state"]["S3"] == 0


def test_only_the_noisy_rules_extend_the_noise_layout():
    for value in get_args(PreyStrategy):
        d = draws(record(load_config("paper", overrides=[f"prey.strategy={value}"])), 16, 6,
                  _NO_LISTS, np.zeros(1))
        assert d.size - d.strategy == (16 if value in ("couzin", "vicsek") else 0)


@pytest.mark.parametrize("value", ["couzin", "vicsek"])
def test_the_strategys_draws_follow_the_papers(value):
    # the first step's estimates come from the first normals of the stream: a strategy
    # drawing after them leaves them as the paper's run has them
    cfg = load_config("paper")
    strat = load_config("paper", overrides=[f"prey.strategy={value}"])
    a = step(*init(cfg, [4]))
    b = step(*init(strat, [4]))
    for k in ("w", "vg", "xg", "alarm_pos"):
        assert np.array_equal(getattr(a, k), getattr(b, k)), k
    assert not np.array_equal(a.vel_cmd, b.vel_cmd)


@pytest.mark.parametrize("key, value", [("prey.strategy", "couzin"),
                                        ("predators.strategy", "janosov")])
def test_sparse_equals_fast(key, value):
    cfg = _cfg("point-mass", key, value, "sim.t_max=20")
    runs = []
    for backend in ("fast", "sparse"):
        run = Runner(*init(cfg, [0, 1], backend=backend))
        out = []
        while not run.state.done.all():
            out.append(run.step().pos.copy())
        runs.append(np.array(out))
    assert np.array_equal(runs[0], runs[1])


def test_strategy_radii_within_the_neighbour_lists():
    from baitball.errors import ConfigError
    for sets in (["prey.strategy=couzin", "prey.r_c=2.5"],
                 ["prey.strategy=vicsek", "prey.vicsek.r=3.5"],
                 ["prey.strategy=boids", "prey.boids.r_nbr=4"]):
        with pytest.raises(ConfigError, match="at most max"):
            load_config("paper", overrides=sets)
    load_config("paper", overrides=["prey.r_c=2.5"])       # the paper reads none of them
    with pytest.raises(ConfigError, match="must nest"):
        load_config("paper", overrides=["prey.couzin.r_o=0.5"])


def test_bench_times_the_paper_episode_under_every_strategy():
    from baitball.bench import plan, strategy_sets, strategy_table
    sets = strategy_sets()
    assert len(sets) == len(PREY) + len(PREDATORS) and sets[0] == "prey.strategy=couzin"
    for cases in (plan(quick=True, peers=False), plan(strategies_only=True)):
        got = [c.get("strategy") for c in cases if c["case"] == "paper"
               and c["mode"] == "point-mass"]
        assert got == [None] + sets
    assert all(c["case"] == "paper" for c in plan(strategies_only=True))
    rows = [dict(case="paper", mode="point-mass", backend="fast", steps=500, steps_per_s=1e4),
            dict(case="paper", mode="point-mass", backend="fast", steps=300, steps_per_s=5e3,
                 strategy=sets[0]),
            dict(case="paper", mode="point-mass", backend="fast", strategy=sets[1],
                 error="boom")]
    lines = strategy_table(rows)
    assert lines[2].split() == ["paper", "500", "10000.0", "1.00x"]
    assert lines[3].split() == [sets[0], "300", "5000.0", "0.50x"]
    assert "ERROR: boom" in lines[4]
