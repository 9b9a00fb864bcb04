"""Finite by construction, bounded work: the Runner's guard and the run budget."""

from __future__ import annotations

import math
import re

import numpy as np
import pytest

from baitball.config import ConfigError, load_config
from baitball.engine import GUARD_EVERY, Runner, check_finite, init
from baitball.errors import BudgetError, NonFiniteError
from baitball.recorder import MAX_STEPS, check_budget, simulate
from baitball.schema import TRAJECTORY, frame_bytes

SHORT = ["sim.mode=point-mass", "sim.t_max=30"]


def _poisoned(cfg, value=1e200):
    """A batch whose prey 2 starts at a finite but huge position: the first step squares
    distances to it and overflows (the configuration's bounds forbid this start)."""
    eng, st = init(cfg, [0, 1])
    st.pos[1, 2] = value
    return eng, st


def test_the_guard_names_the_first_non_finite_step():
    cfg = load_config("paper", overrides=SHORT)
    eng, st = _poisoned(cfg)
    run = Runner(eng, st)  # the start itself is finite
    with pytest.raises(NonFiniteError) as err:
        for _ in range(2 * GUARD_EVERY):
            run.step()
    line = str(err.value)
    assert "\n" not in line
    # found at a check (step GUARD_EVERY), reported at the step it happened: the first
    assert re.search(r"the .+ of (prey|predator) \d+ became (nan|inf|-inf) at t = 0\.1 s "
                     r"\(step 1\), episode 1 of the batch", line), line
    assert err.value.row == 1


def test_a_check_at_every_step_finds_the_same_step():
    cfg = load_config("paper", overrides=SHORT)
    eng, st = _poisoned(cfg)
    run = Runner(eng, st, check_every=1)
    with pytest.raises(NonFiniteError, match=r"at t = 0\.1 s \(step 1\)"):
        run.step()


def test_a_non_finite_start_is_refused_at_once():
    cfg = load_config("paper", overrides=SHORT)
    eng, st = init(cfg, [0])
    st.w[0, 5, 1] = np.nan
    with pytest.raises(NonFiniteError, match=r"food estimate w of prey 5 became nan at "
                                             r"t = 0 s \(step 0\)"):
        Runner(eng, st)


def test_the_guard_stays_quiet_on_finite_runs_and_kill_times_may_be_nan():
    cfg = load_config("paper", overrides=SHORT)
    eng, st = init(cfg, [0, 1, 2])
    run = Runner(eng, st, check_every=1)
    while not run.state.done.all():
        run.step()
    assert np.isnan(run.state.kill_time).any() or np.isnan(run.state.escape_time).any()
    check_finite(run.state)  # no error


def test_simulate_names_the_seed_of_a_failed_episode(monkeypatch):
    import baitball.recorder as rec
    cfg = load_config("paper", overrides=SHORT)
    real = rec.init

    def poisoned(cfg, seeds, backend="auto"):
        eng, st = real(cfg, seeds, backend=backend)
        st.pos[1, 0] = 1e200
        return eng, st

    monkeypatch.setattr(rec, "init", poisoned)
    with pytest.raises(NonFiniteError, match=r"in the episode of seed 12: "):
        simulate(cfg, [11, 12], record=False)


# -- budget -----------------------------------------------------------------------------

def test_steps_beyond_the_budget_are_refused_with_the_option_and_the_time():
    cfg = load_config("paper", overrides=["sim.t_max=1e6", "sim.dt=0.01"])
    steps = math.ceil(1e6 / 0.01)
    assert steps > MAX_STEPS
    with pytest.raises(BudgetError) as err:
        simulate(cfg, 0)  # refused before any work
    line = str(err.value)
    assert f"{steps:,} steps" in line and "--max-steps" in line and "max_steps=" in line
    assert re.search(r"about [\d.]+ (h|days) of work", line), line
    assert check_budget(cfg, max_steps=steps, record=False)["steps"] == steps


def test_a_recording_beyond_the_budget_is_refused():
    cfg = load_config("paper", overrides=["prey.count=20000", "sim.t_max=300",
                                          "prey.start.spacing=0.04", "prey.start.cols=null"])
    mb = (3000 + 1) * frame_bytes(20000, 6) / 2 ** 20
    with pytest.raises(BudgetError, match=f"{mb:,.0f} MB .*--max-record-mb"):
        check_budget(cfg)
    assert check_budget(cfg, record=False)["record_mb"] == 0.0
    assert check_budget(cfg, max_record_mb=mb + 1)["record_mb"] == pytest.approx(mb)


def test_the_record_estimate_is_the_recorded_size():
    cfg = load_config("paper", overrides=["sim.mode=point-mass", "sim.t_max=3",
                                          "prey.count=5", "predators.count=2"])
    traj = simulate(cfg, 0)[0].trajectory
    T = len(traj["t"])
    framed = sum(traj[k].nbytes for k, (shape, *_) in TRAJECTORY.items()
                 if shape and shape[0] == "T")
    assert framed == T * frame_bytes(5, 2)


@pytest.mark.parametrize("override, field", [
    ("sim.dt=5e-324", "sim.dt"),
    ("sim.dt=1e-7", "sim.dt"),
    ("sim.t_max=1e7", "sim"),          # 1e8 steps at dt 0.1 is fine; at 1e-3 it is not
])
def test_dt_is_bounded_below_and_relative_to_t_max(override, field):
    extra = ["sim.dt=0.001"] if field == "sim" else []
    with pytest.raises(ConfigError, match=field):
        load_config("paper", overrides=[override, *extra])
    load_config("paper", overrides=["sim.dt=1e-6", "sim.t_max=100"])  # the bounds themselves


def test_no_seeds_give_no_runs_on_every_backend():
    cfg = load_config("paper", overrides=SHORT)
    for backend in ("auto", "fast", "sparse"):
        for record in (True, False):
            assert simulate(cfg, [], record=record, backend=backend) == []
    with pytest.raises(ValueError, match="backend 'nope'"):
        simulate(cfg, [], backend="nope")
