"""The batch machinery: threads, finished rows, stepping into ``out``, packed states,
cell and Verlet lists, external actions, and a smoke test of ``baitball bench``.

Every path is held to the plain one (``step`` of single episodes) bit for bit; the
sparse backend, whose noise stream differs, to the fast one with every noise scale at
zero. The golden files (tests/golden) hold the plain path to the model's published runs.
"""

from __future__ import annotations

import functools
import json
import subprocess
import sys

import numpy as np
import pytest

from baitball.engine import entries as kernels
from baitball.engine import layout
from baitball.engine.state import State
from baitball.bench import ScaleScenario, scale_check
from baitball.config import load_config
from baitball.engine import Actions, Runner, advance, decide, init, step
from baitball.engine.state import alarm_table

def _assert_same(a, b, where=""):
    for k, va in a.arrays().items():
        vb = getattr(b, k)
        assert va.shape == vb.shape and va.dtype == vb.dtype, f"{k} {where}"
        assert np.array_equal(va, vb, equal_nan=True), f"{k} differs {where}"


def _episode(cfg, seeds, backend, max_steps=10 ** 6):
    eng, st = init(cfg, seeds, backend=backend)
    out = [st]
    while not st.done.all() and len(out) <= max_steps:
        st = step(eng, st)
        out.append(st)
    return out


def test_fast_batch_equals_singles_and_uses_threads(monkeypatch):
    monkeypatch.setattr(kernels, "THREADS", 2)
    cfg = load_config("paper", overrides=["sim.mode=unicycle"])
    seeds = list(range(16))  # 16 episodes: two threads of 8
    eng, st = init(cfg, seeds, backend="fast")
    singles = [init(cfg, [s], backend="fast") for s in seeds]
    for _ in range(40):
        st = step(eng, st)
        singles = [(e, step(e, s)) for e, s in singles]
    for b, (_, s) in enumerate(singles):
        _assert_same(st.row(b), s, f"episode {b}")


@functools.lru_cache(maxsize=None)
def _ending_apart(backend, mode):
    """Three paper episodes, stepped plainly; they end at different steps."""
    cfg = load_config("paper", overrides=[f"sim.mode={mode}", "sim.t_max=150"])
    return cfg, [0, 1, 2], _episode(cfg, [0, 1, 2], backend)


@pytest.mark.parametrize("backend", ["fast", "sparse"])
@pytest.mark.parametrize("mode", ["point-mass", "unicycle"])
def test_stepping_into_out_equals_stepping(backend, mode):
    # two states in turn; the batch's episodes end at different steps, so finished
    # rows are carried over while others run
    cfg, seeds, want = _ending_apart(backend, mode)
    eng, st = init(cfg, seeds, backend=backend)
    spare = st.copy()
    ends = set()
    for i, w in enumerate(want[1:], 1):
        st, spare = step(eng, st, out=spare), st
        _assert_same(w, st, f"at step {i}")
        ends.add(int(st.done.sum()))
    assert len(ends) > 2  # some finished before others
    with pytest.raises(ValueError, match="share"):
        step(eng, st, out=st)
    _, other = init(cfg, seeds[:2], backend=backend)
    with pytest.raises(ValueError, match="batch 2"):
        step(eng, st, out=other)


@pytest.mark.parametrize("backend", ["fast", "sparse"])
@pytest.mark.parametrize("mode", ["point-mass", "unicycle"])
def test_runner_equals_stepping(backend, mode):
    cfg, seeds, want = _ending_apart(backend, mode)
    eng, st = init(cfg, seeds, backend=backend)
    run = Runner(eng, st)
    previous = run.state
    for i, w in enumerate(want[1:], 1):
        got = run.step()
        _assert_same(w, got, f"at step {i}")
        _assert_same(want[i - 1], previous, f"the state before, at step {i}")
        previous = got
    assert len({int(s) for s in want[-1].steps}) > 1  # rows ended apart
    # external actions take the general path, on the runner's states
    M = cfg.prey.count + cfg.predators.count
    act = Actions(np.zeros((3, M), dtype=bool))
    eng2, st2 = init(cfg, seeds, backend=backend)
    run2 = Runner(eng2, st2)
    for i in range(5):
        _assert_same(want[i + 1], run2.step(act if i % 2 else None), f"actions, step {i}")


def test_packed_states_are_views_of_their_buffers():
    cfg = load_config("paper", overrides=["sim.mode=point-mass"])
    eng, st = init(cfg, [3, 4], backend="fast")
    bufs, views = layout.pack(st.arrays())
    packed = State(n_prey=st.n_prey, **{**st.arrays(), **views})
    _assert_same(st, packed)
    assert layout.buffers(packed) is not None
    for (dtype, names), buf in zip(layout.PACKED, bufs):
        assert buf.dtype == dtype
        assert sum(getattr(packed, k).size for k in names) == buf.size
        for k in names:
            assert np.shares_memory(getattr(packed, k), buf), k
    names = [k for _, group in layout.PACKED for k in group]
    # every field of a dense state but the message ring, which a runner's states share
    assert sorted(names + list(layout.SHARED)) == sorted(st.arrays())
    # a state whose fields are separate arrays is not packed
    assert layout.buffers(State(n_prey=st.n_prey, **{k: a.copy() for k, a in
                                                     st.arrays().items()})) is None


def test_the_compiled_unpack_cuts_the_buffers_as_pack_lays_them_out():
    cfg = load_config("paper", overrides=["sim.mode=point-mass"])
    _, st = init(cfg, [3, 4], backend="fast")
    g = layout.unpack(layout.buffers(st), layout.groups(st).messages, 2, st.n_prey,
                      st.mode.shape[1], 1)
    for group, names in layout.GROUP_FIELDS.items():
        for k in names:
            np.testing.assert_array_equal(getattr(getattr(g, group), k), getattr(st, k),
                                          err_msg=k)


def test_batch_with_finished_episodes_equals_its_single_episodes():
    cfg = load_config("paper", overrides=["sim.mode=point-mass"])
    seeds = list(range(4))
    batch = _episode(cfg, seeds, "fast")
    assert len(set(batch[-1].steps.tolist())) > 1  # they ended at different steps
    for b, seed in enumerate(seeds):
        single = _episode(cfg, [seed], "fast")
        for i, s in enumerate(batch):
            _assert_same(s.row(b), single[min(i, len(single) - 1)], f"{seed} at step {i}")


def test_cell_lists_give_the_all_pairs_result(monkeypatch):
    cfg = load_config("paper", overrides=["sim.mode=point-mass"])
    ref = _episode(cfg, [1], "fast", max_steps=250)
    monkeypatch.setattr(kernels, "CELL_THRESHOLD", 0)
    fast = _episode(cfg, [1], "fast", max_steps=250)
    for i, (a, b) in enumerate(zip(ref, fast)):
        _assert_same(a, b, f"at step {i}")


def test_decide_and_advance_with_actions_match_step(monkeypatch):
    for mode, kind in (("unicycle", "inputs"), ("point-mass", "velocity")):
        cfg = load_config("paper", overrides=[f"sim.mode={mode}", "controller.kind=kanayama"])
        rng = np.random.default_rng(7)
        (er, sr), (ef, sf) = init(cfg, [3, 4], "fast"), init(cfg, [3, 4], "fast")
        M = cfg.prey.count + cfg.predators.count
        moved = 0.0
        for _ in range(60):
            mask = rng.random((2, M)) < 0.3
            cmd = rng.uniform(-1.5, 1.5, (2, M, 2))
            act = Actions(mask, **{kind: cmd})
            dr = decide(er, sr)
            new = advance(er, sr, dr, act)
            sf = step(ef, sf, act)
            _assert_same(new, sf, mode)
            if kind == "velocity":  # the commanded velocities were obeyed, clipped to
                # v_max / u1_margin
                v_max = np.r_[[cfg.prey.v_max] * cfg.prey.count, [cfg.predators.v_max]
                              * cfg.predators.count] / cfg.vehicle.u1_margin
                n = np.linalg.norm(cmd, axis=-1)
                want = cmd * np.minimum(1.0, v_max / n)[..., None]
                go = mask & np.concatenate(
                    [sr.alive, np.ones((2, cfg.predators.count), dtype=bool)], axis=1)
                np.testing.assert_allclose(new.vel[go], want[go], atol=1e-12)
            moved += np.abs(new.pos - sr.pos).sum()
            sr = new
        assert moved > 0


@pytest.mark.parametrize("cells", [False, True])
def test_sparse_equals_fast(monkeypatch, cells):
    # the same noise and the same lists: only the capacities of the alarm and held lists differ
    cfg = load_config("paper", overrides=["sim.mode=point-mass"])
    ref = _episode(cfg, [0, 1], "fast")
    if cells:
        monkeypatch.setattr(kernels, "CELL_THRESHOLD", 0)
    sp = _episode(cfg, [0, 1], "sparse")
    assert len(ref) == len(sp)
    N, P = cfg.prey.count, cfg.predators.count
    for i, (a, b) in enumerate(zip(ref, sp)):
        for k, va in a.arrays().items():
            if not k.startswith(("alarm", "held")):
                assert np.array_equal(va, getattr(b, k), equal_nan=True), f"{k} at step {i}"
        n = (a.held_key >= 0).sum(axis=1).max()  # the same held noise, listed alike
        np.testing.assert_array_equal(a.held_key[:, :n], b.held_key[:, :n])
        np.testing.assert_array_equal(a.held[:, :n], b.held[:, :n])
        for x, y in zip(alarm_table(a.alarm_key, a.alarm_pos, a.alarm_ttl, N, P),
                        alarm_table(b.alarm_key, b.alarm_pos, b.alarm_ttl, N, P)):
            np.testing.assert_array_equal(x, y)
    assert sp[-1].alarm_key.shape[1] < N * P == ref[-1].alarm_key.shape[1]


def test_sparse_verlet_lists_change_nothing(monkeypatch):
    # no lists, the default skin, and a skin so thin the lists are remade every step
    cfg = load_config("paper", overrides=ScaleScenario().overrides(300, 6, "unicycle"))
    runs = []
    for skin in (0.0, kernels.VERLET_SKIN, 0.05):
        monkeypatch.setattr(kernels, "VERLET_SKIN", skin)
        runs.append(_episode(cfg, [2], "sparse", max_steps=40))
    for other in runs[1:]:
        for i, (a, b) in enumerate(zip(runs[0], other)):
            _assert_same(a, b, f"at step {i}")


def test_sparse_scale_case_is_valid_and_has_no_dense_arrays():
    n, p = 1500, 12
    cfg = load_config("paper", overrides=ScaleScenario().overrides(n, p, "unicycle"))
    eng, st = init(cfg, [5], backend="sparse")
    states = [st]
    for _ in range(8):
        states.append(step(eng, states[-1]))
    for s in states:  # at the preset's dt every step opens a window: no held noise
        assert max(a.size for a in s.arrays().values()) < n * p
    check = scale_check(cfg, states)
    assert check["valid"], check
    assert check["killed"] + check["escaped"] + check["alive"] == n
    # the school keeps the paper's density: nearest neighbours about 0.8 apart
    assert 0.3 < check["min_prey_distance"] <= 0.8 + 4 * cfg.prey.start.jitter


def test_sparse_held_noise_lists_a_steps_measurements_and_no_more():
    # each live prey's food, each pair within a detection or sighting radius, at most
    # one node of interest a predator; the last step of a window keeps none
    n, p = 1500, 12
    cfg = load_config("paper", overrides=ScaleScenario().overrides(n, p, "unicycle")
                      + ["sim.dt=0.05"])
    eng, st = init(cfg, [5], backend="sparse")
    for i in range(6):
        new = step(eng, st)
        x, xp = st.pos[0, :n], st.pos[0, n:]
        act = st.alive[0] & ~st.escaped[0]
        d = np.linalg.norm(x[act, None] - xp[None], axis=2)
        pairs = (d <= cfg.prey.r_d).sum() + (d <= cfg.predators.r_sense).sum()
        listed = (new.held_key[0] >= 0).sum()
        if i % 2:
            assert listed == 0
        else:
            assert new.held_key.shape[1] == listed
            assert 0 <= listed - st.alive[0].sum() - pairs <= p
        st = new


def test_scale_scenario_fits_the_school_in_the_arena():
    for n, p in ((1_000, 10), (100_000, 100)):
        cfg = load_config("paper", overrides=ScaleScenario().overrides(n, p, "point-mass"))
        from baitball.geometry import grid_positions
        x = grid_positions(n, cfg.prey.start.center, cfg.prey.start.spacing)
        xp = grid_positions(p, cfg.predators.start.center, cfg.predators.start.spacing)
        a = cfg.sim.arena
        assert np.abs(x).max() < a and np.abs(xp).max() < a
        assert np.abs(cfg.food.position).max() < a
        assert cfg.prey.start.spacing == load_config("paper").prey.start.spacing


@pytest.mark.slow
def test_bench_quick_smoke(tmp_path):
    out = tmp_path / "rows.jsonl"
    res = subprocess.run([sys.executable, "-m", "baitball.cli", "bench", "--quick", "--json",
                          str(out)], capture_output=True, text=True, timeout=900)
    assert res.returncode == 0, res.stdout + res.stderr
    rows = [json.loads(line) for line in out.read_text().splitlines()]
    assert rows[0]["case"] == "machine"
    rows = rows[1:]
    need = {"case", "mode", "n_prey", "n_predators", "batch", "steps", "steps_per_s",
            "agent_steps_per_s", "wall_s", "peak_rss_mb"}
    for r in rows:
        assert "error" not in r, r
        assert need <= set(r), r
        assert r["steps_per_s"] > 0 and r["peak_rss_mb"] > 0
        assert r["agent_steps_per_s"] == pytest.approx(
            r["steps_per_s"] * r["batch"] * (r["n_prey"] + r["n_predators"]))
    cases = {(r["case"], r.get("mode"), r.get("backend")) for r in rows}
    for mode in ("point-mass", "unicycle"):
        assert ("paper", mode, "fast") in cases
    from baitball.bench import strategy_sets
    assert {r["strategy"] for r in rows if r["case"] == "paper" and "strategy" in r} == \
        set(strategy_sets())
    assert "the paper episode under each strategy" in res.stdout
    assert {r["batch"] for r in rows if r["case"] == "batch"} == {1, 4, 16}
    scale = [r for r in rows if r["case"] == "scale"]
    assert len(scale) == 4 and all(r["valid"] for r in scale)
    assert sorted(r["obstacles"] for r in scale) == [0, 0, 0, 20]
    for r in rows:
        if r["case"] == "peer":
            assert r["peer"] and r["ratio"] > 0
    assert "steps/s" in res.stdout


def test_targets_read_the_rows():
    from baitball.bench import format_target, targets
    rows = [dict(case="paper", mode="point-mass", backend="fast", steps_per_s=61000.0),
            dict(case="paper", mode="unicycle", backend="fast", steps_per_s=24000.0),
            dict(case="peer", peer="VMAS simple_tag", batch=1024, ratio=41.0),
            dict(case="peer", peer="MPE2 simple_tag (parallel)", batch=1, ratio=99.0),
            dict(case="peer", peer="MPE2 simple_tag (aec)", batch=1, error="boom"),
            dict(case="scale", mode="point-mass", n_prey=10_000, steps_per_s=26.0,
                 obstacles=0),
            dict(case="scale", mode="point-mass", n_prey=10_000, steps_per_s=14.0,
                 obstacles=200),
            dict(case="scale", mode="point-mass", n_prey=100_000, peak_rss_mb=400.0,
                 growth_exponent_total=1.2, nlogn_exponent_total=1.11),
            dict(case="env", api="parallel", batch=1, agent_steps_per_s=29_000.0),
            dict(case="env", api="make_vec", batch=256, agent_steps_per_s=500_000.0),
            dict(case="compile", cold_s=25.0, cached_s=1.0)]
    got = {t["target"]: t["met"] for t in targets(rows)}
    assert got == {
        "paper episode, point-mass, steps/s": True,
        "paper episode, unicycle, steps/s": False,
        "B = 1024, point-mass agent-steps/s over VMAS simple_tag's": True,
        "B = 1, point-mass agent-steps/s over MPE2 simple_tag's (parallel)": False,
        "B = 1, point-mass agent-steps/s over MPE2 simple_tag's (aec)": None,
        "10,000 prey + 100 predators, point-mass, steps/s": True,
        "10,000 prey + 100 predators, unicycle, steps/s": None,
        "10,000 prey + 100 predators among 200 obstacles, point-mass, steps/s": False,
        "100,000 prey, peak RSS MB": True,
        "cost per step from 1,000 to 100,000 prey: exponent of N (N log N's)": False,
        "PettingZoo parallel_env, one point-mass episode, agent-steps/s": False,
        "gymnasium.make_vec Hunt-v0 x256, point-mass, agent-steps/s": True,
        "first run, compiling, wall s": False,
        "cached run of the paper scenario, wall s": True}
    lines = [format_target(t) for t in targets(rows)]
    assert lines[1].split()[0] == "MISSED" and "not measured" in lines[4]
    assert "<= 10" in lines[-2] and ">= 400,000" in lines[-3] and ">= 60,000" in lines[0]


