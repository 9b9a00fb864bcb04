"""Sweeps on the local backend: rows equal direct simulations, resume, keep-runs, refusals."""

import json
import textwrap

import numpy as np
import pytest

from baitball.config import load_config
from baitball.recorder import simulate
from baitball.errors import BudgetError
from baitball.sweep.runner import batch_size, fit_record, make_tasks, run_sweep
from baitball.sweep.spec import parse_spec
from baitball.sweep.store import JOURNAL, MANIFEST, PARQUET, StoreError, read_rows

SPEC = """
    base:
      set: {sim.mode: point-mass, sim.t_max: 20}
    grid:
      predators.count: [4, 6]
    random:
      samples: 2
      ranges:
        predators.lambda: {uniform: [1.1, 1.5]}
    seeds: 2
    root_seed: 5
"""


@pytest.fixture
def spec(tmp_path):
    p = tmp_path / "spec.yaml"
    p.write_text(textwrap.dedent(SPEC))
    return parse_spec(p)


def flat(d, prefix=""):
    out = {}
    for k, v in d.items():
        if isinstance(v, dict):
            out.update(flat(v, prefix + k + "."))
        else:
            out[prefix + k] = v
    return out


def expected_rows(spec):
    """Each point simulated directly from --set style overrides, seeds from SeedSequence."""
    rows = []
    for p in spec.points:
        over = ["sim.mode=point-mass", "sim.t_max=20"] + \
            [f"{k}={v!r}" for k, v in p.values.items()]
        seeds = []
        for k in range(spec.seeds):
            i = p.index * spec.seeds + k
            ss = np.random.SeedSequence(5).spawn(1)[0].spawn(i + 1)[i]
            seeds.append(int(ss.generate_state(1, dtype=np.uint64)[0]) // 2)
        for k, run in enumerate(simulate(load_config("paper", None, over), seeds,
                                         record=False)):
            rows.append({"run": p.index * spec.seeds + k, "point": p.index, "replicate": k,
                         **p.values, **flat(run.summary)})
    return rows


def test_rows_equal_direct_simulations(spec, tmp_path):
    out = tmp_path / "sweep"
    res = run_sweep(spec, out, workers=1, quiet=True)
    assert (res.total, res.before, res.new) == (8, 0, 8)
    assert read_rows(out) == expected_rows(spec)
    man = json.loads((out / MANIFEST).read_text())
    assert man["seeds"] == [r.seed for r in spec.runs()]
    assert man["keys"] == ["predators.count", "predators.lambda"]
    assert man["version"] and man["n_runs"] == 8 and man["spec"]["seeds"] == 2
    assert (out / PARQUET).exists()


def test_batching_does_not_change_rows(spec, tmp_path):
    # (a process pool against direct simulations: tests/e2e/test_sweep_dask.py)
    run_sweep(spec, tmp_path / "a", workers=1, batch=1, quiet=True)
    run_sweep(spec, tmp_path / "b", workers=1, batch=2, quiet=True)
    assert read_rows(tmp_path / "a") == read_rows(tmp_path / "b")


def test_resume_skips_finished_runs(spec, tmp_path):
    out = tmp_path / "sweep"
    run_sweep(spec, out, workers=1, quiet=True)
    full = read_rows(out)
    path = out / JOURNAL
    lines = path.read_bytes().splitlines(keepends=True)
    kept = lines[:3] + [lines[5]]
    path.write_bytes(b"".join(kept) + lines[6][:40])  # an interruption mid-write
    (out / PARQUET).unlink()
    with pytest.raises(StoreError, match="--resume"):
        run_sweep(spec, out, workers=1, quiet=True)
    res = run_sweep(spec, out, workers=1, quiet=True, resume=True)
    assert (res.before, res.new) == (4, 4)
    lines = path.read_bytes().splitlines()
    assert len(lines) == 8 and sorted(json.loads(x)["run"] for x in lines) == list(range(8))
    assert read_rows(out) == full and (out / PARQUET).exists()
    res = run_sweep(spec, out, workers=1, quiet=True, resume=True)  # nothing left
    assert (res.before, res.new) == (8, 0)


def test_resume_refuses_another_sweep(spec, tmp_path):
    out = tmp_path / "sweep"
    run_sweep(spec, out, workers=1, quiet=True, batch=8)
    other = tmp_path / "other.yaml"
    other.write_text(textwrap.dedent(SPEC).replace("root_seed: 5", "root_seed: 6"))
    with pytest.raises(StoreError, match="different sweep"):
        run_sweep(parse_spec(other), out, workers=1, quiet=True, resume=True)
    bad = tmp_path / "bad"
    bad.mkdir()
    (bad / JOURNAL).write_text("")
    with pytest.raises(StoreError, match="no manifest"):
        run_sweep(spec, bad, workers=1, quiet=True)


def test_resume_refuses_a_foreign_row(spec, tmp_path):
    out = tmp_path / "sweep"
    run_sweep(spec, out, workers=1, quiet=True)
    path = out / JOURNAL
    rows = [json.loads(x) for x in path.read_text().splitlines()]
    rows[0]["seed"] += 1
    path.write_text("".join(json.dumps(r) + "\n" for r in rows[:4]))
    with pytest.raises(StoreError, match="does not belong"):
        run_sweep(spec, out, workers=1, quiet=True, resume=True)


def test_keep_runs(spec, tmp_path):
    out = tmp_path / "sweep"
    run_sweep(spec, out, workers=1, quiet=True, keep_runs=True)
    rows = read_rows(out)
    for row in rows:
        d = out / "runs" / f"{row['run']:06d}"
        summary = json.loads((d / "summary.json").read_text())
        assert summary["seed"] == row["seed"] and summary["killed"] == row["killed"]
        assert (d / "trajectory.npz").stat().st_size > 0
        cfg = load_config(None, d / "config.yaml")
        assert cfg.predators.count == row["predators.count"]
        assert cfg.predators.lambda_ == row["predators.lambda"]


def test_batches():
    assert batch_size(1000, 2, False) == 64
    assert batch_size(24, 2, False) == 6
    assert batch_size(3, 8, False) == 1
    assert batch_size(1000, 2, True) == 8
    assert batch_size(1000, 2, False, batch=5) == 5


def test_tasks_cover_every_run_once(spec):
    runs = spec.runs()[1:]  # one run already done
    tasks = make_tasks(spec, runs, 3, False)
    got = [r.index for t in tasks for r in t.runs]
    assert got == [r.index for r in runs]
    assert all(len({r.point for r in t.runs}) == 1 and len(t.runs) <= 3 for t in tasks)
    assert all(t.config["predators"]["count"] == spec.points[t.point].values["predators.count"]
               for t in tasks)


def test_columns_that_vary_by_point(tmp_path):
    """Unicycle rows carry tracking columns point-mass rows lack; both tables keep them."""
    p = tmp_path / "modes.yaml"
    p.write_text("base: {set: {sim.t_max: 3}}\ngrid: {sim.mode: [point-mass, unicycle]}\n"
                 "seeds: 1\n")
    out = tmp_path / "sweep"
    run_sweep(parse_spec(p), out, workers=1, quiet=True)
    pm, uni = read_rows(out)
    assert pm["sim.mode"] == "point-mass" and pm["tracking_rms"] is None
    assert "tracking_rms.prey.position" not in pm
    assert uni["tracking_rms.prey.position"] >= 0 and "tracking_rms" not in uni
    import pandas as pd

    df = pd.read_parquet(out / PARQUET)
    assert list(df["sim.mode"]) == ["point-mass", "unicycle"]
    assert df["tracking_rms.prey.position"].isna().tolist() == [True, False]


def test_compiled_engine_gives_the_same_rows(spec, tmp_path):
    run_sweep(spec, tmp_path / "fast", workers=1, quiet=True, engine="fast")
    assert read_rows(tmp_path / "fast") == expected_rows(spec)


def test_a_batch_of_recorded_runs_is_held_to_the_record_budget():
    # a batch keeps its runs' trajectories at once: no more of them than the budget holds
    assert fit_record(8, None, per_run_mb=300.0, budget_mb=2048.0) == 6
    assert fit_record(4, None, per_run_mb=300.0, budget_mb=2048.0) == 4
    assert fit_record(8, None, per_run_mb=5000.0, budget_mb=2048.0) == 1  # one run: its own check
    assert fit_record(64, None, per_run_mb=0.0, budget_mb=1.0) == 64      # nothing recorded
    assert fit_record(6, 6, per_run_mb=300.0, budget_mb=2048.0) == 6
    with pytest.raises(BudgetError, match=r"^--batch 7: 7 recorded runs at once would take "
                                          r"2,100 MB, over the budget of 2048 MB \(at most "
                                          r"6 fit; raise it with --max-record-mb\)$"):
        fit_record(7, 7, per_run_mb=300.0, budget_mb=2048.0)


def test_a_too_large_batch_of_kept_runs_is_refused_before_anything_is_written(spec, tmp_path):
    out = tmp_path / "sweep"
    with pytest.raises(BudgetError, match="--batch 4: 4 recorded runs at once"):
        run_sweep(spec, out, keep_runs=True, batch=4, quiet=True, max_record_mb=0.5)
    assert not out.exists() and sorted(p.name for p in tmp_path.iterdir()) == ["spec.yaml"]
