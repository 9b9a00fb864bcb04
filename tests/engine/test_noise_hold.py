"""The measurement noise defined in time (``sim.noise_hold``, docs/model.md §5.4 "dt"):
each observer-target pair's noise is drawn once per window and held within it, from the
same draws of the episode's stream at any hold."""

from __future__ import annotations

import numpy as np
import pytest

from baitball.config import load_config
from baitball.engine import init, step
from baitball.models import estimation as est


def _run(overrides, n_steps, backend="fast"):
    cfg = load_config("paper", overrides=overrides)
    eng, st = init(cfg, [3], backend=backend)
    states = [st]
    for _ in range(n_steps):
        states.append(step(eng, states[-1]))
    return eng, states


def _held(st, kind):
    """{(observer, target): noise} of the measurements of ``kind`` at the last step."""
    N, P = st.n_prey, st.mode.shape[1]
    out = {}
    for key, z in zip(st.held_key[0], st.held[0]):
        if key < 0:
            break
        for o in range(N + P):
            for t in range(N + P):
                if est.held_key(kind, N, P, o, t) == key and (kind != est.FOOD or t == 0):
                    out[o, t] = tuple(z[:3])
    return out


def test_windows_of_one_step_are_a_fresh_draw_every_step():
    # at dt = hold every step opens a window: the runs are those of no hold, bit for bit
    _, a = _run(["sim.noise_hold=0.1"], 150)
    _, b = _run(["sim.noise_hold=0"], 150)
    for i, (x, y) in enumerate(zip(a, b)):
        for k, va in x.arrays().items():
            assert np.array_equal(va, getattr(y, k), equal_nan=True), f"{k} at step {i}"


def test_the_stream_gives_the_same_draws_at_any_hold():
    # holding changes which draws a measurement uses, not how many are drawn
    on = ["sim.dt=0.05", "sim.mode=point-mass"]
    ea, a = _run(on + ["sim.noise_hold=0.1"], 40)
    eb, b = _run(on + ["sim.noise_hold=0"], 40)
    np.testing.assert_array_equal(ea.streams, eb.streams)
    assert not np.array_equal(a[-1].pos, b[-1].pos)


@pytest.mark.parametrize("kind", [est.FOOD, est.SIGHT])
def test_a_pairs_noise_is_held_within_its_window_and_drawn_anew_after(kind):
    # dt = 0.025, windows of 0.1 s: steps 0-3 share window 0, steps 4-7 window 1. A
    # step lists what it measured for the next; the last of a window lists nothing
    _, sts = _run(["sim.dt=0.025", "sim.noise_hold=0.1"], 8)
    by_step = [_held(st, kind) for st in sts[1:]]  # the measurements of steps 0..7
    assert by_step[3] == {} and by_step[7] == {}
    pairs = set(by_step[0]).intersection(*by_step[1:3], *by_step[4:7])
    assert len(pairs) >= 6  # every prey's food; predators seeing the school
    for pair in pairs:
        first, second = by_step[0][pair], by_step[4][pair]
        assert all(by_step[i][pair] == first for i in range(3))
        assert all(by_step[i][pair] == second for i in range(4, 7))
        assert first != second


def test_without_a_hold_nothing_is_kept():
    # every step opens a window: each measurement takes the step's own draws
    _, sts = _run(["sim.dt=0.025", "sim.noise_hold=0"], 6)
    assert all((st.held_key < 0).all() for st in sts)


def test_sparse_holds_what_fast_holds():
    # the backends list the same measurements with the same noise at a hold of 4 steps
    runs = [_run(["sim.dt=0.025", "sim.mode=point-mass"], 200, backend)[1]
            for backend in ("fast", "sparse")]
    for i, (a, b) in enumerate(zip(*runs)):
        n = (a.held_key[0] >= 0).sum()
        assert (np.diff(a.held_key[0, :n]) > 0).all(), f"step {i}: keys not ascending"
        assert (b.held_key[0] >= 0).sum() == n, f"step {i}"
        np.testing.assert_array_equal(a.held_key[0, :n], b.held_key[0, :n])
        np.testing.assert_array_equal(a.held[0, :n], b.held[0, :n])
        np.testing.assert_array_equal(a.pos, b.pos)
