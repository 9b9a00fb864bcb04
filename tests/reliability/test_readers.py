"""Readers check what they read: trajectory.npz and summary.json against the one schema,
only the members needed, sweep rows against the manifest."""

from __future__ import annotations

import io
import json
import shutil
import zipfile

import numpy as np
import pytest

from baitball.config import load_config
from baitball.errors import RunDataError, StoreError
from baitball.recorder import npz_bytes, simulate, write_run
from baitball.schema import TRAJECTORY, check_summary, check_trajectory
from baitball.storage import DirLock, write_marker
from baitball.viz.rundata import load_run


@pytest.fixture(scope="module")
def tiny(tmp_path_factory):
    """A real run: 4 prey, 2 predators, point-mass, 6 s."""
    cfg = load_config("paper", overrides=["sim.mode=point-mass", "sim.t_max=6",
                                          "prey.count=4", "predators.count=2"])
    run = simulate(cfg, 3)[0]
    d = tmp_path_factory.mktemp("tiny") / "run"
    with DirLock(d, "run"):
        write_run(run, d)
    return d, run


def _copy(tiny, tmp_path):
    d = tmp_path / "run"
    shutil.copytree(tiny[0], d)
    return d


def _rewrite(d, **members):
    """trajectory.npz with some members replaced (None removes one)."""
    with np.load(d / "trajectory.npz") as z:
        arrays = {k: z[k] for k in z.files}
    for k, v in members.items():
        if v is None:
            arrays.pop(k)
        else:
            arrays[k] = v
    (d / "trajectory.npz").write_bytes(npz_bytes(arrays))


def test_the_recorder_writes_by_the_schema(tiny):
    traj = tiny[1].trajectory
    assert set(traj) == set(TRAJECTORY)
    check_trajectory(traj)
    check_summary(tiny[1].summary)


@pytest.mark.parametrize("member, value, problem", [
    # N is the prey_pos's: the other prey arrays are then of another shape
    ("prey_pos", lambda a: a[:, :3], r"prey_alive: expected shape \(\d+, 3\), got \(\d+, 4\)"),
    ("pred_pos", lambda a: a[:-1], r"pred_pos: expected shape"),
    ("pred_state", lambda a: a.astype(float), r"pred_state: expected integers, got dtype float64"),
    ("pred_state", lambda a: np.full_like(a, 7), r"pred_state: values must be predator states 0..4"),
    ("prey_alive", lambda a: a.astype(np.int8), r"prey_alive: expected booleans"),
    ("prey_pos", lambda a: np.where(np.arange(a.size).reshape(a.shape) == 17, np.nan, a),
     r"prey_pos: holds NaN"),
    ("pred_pos", lambda a: a * 1e300, r"pred_pos: (holds an infinite value|values must be within)"),
    ("t", lambda a: a[::-1].copy(), r"t: times must increase"),
    ("kill_time", lambda a: np.full_like(a, 1e9), r"kill_time: values must be times of the run"),
    ("food", lambda a: np.array(["a", "b"]), r"food: expected floats"),
    ("arena", lambda a: np.array(-1.0), r"arena: values must be > 0"),
    ("t", None, r"t: missing"),
])
def test_a_wrong_member_is_named_in_one_line(tiny, tmp_path, member, value, problem):
    d = _copy(tiny, tmp_path)
    with np.load(d / "trajectory.npz") as z:
        old = z[member]
    _rewrite(d, **{member: None if value is None else value(old)})
    with pytest.raises(RunDataError, match=problem) as err:
        load_run(d)
    assert "\n" not in str(err.value) and "trajectory.npz" in str(err.value)


def test_a_killed_prey_cannot_be_escaped_too(tiny, tmp_path):
    d = _copy(tiny, tmp_path)
    with np.load(d / "trajectory.npz") as z:
        alive, esc = z["prey_alive"].copy(), z["prey_escaped"].copy()
    alive[-1, 0], esc[-1, 0] = False, True
    _rewrite(d, prey_alive=alive, prey_escaped=esc)
    with pytest.raises(RunDataError, match="prey_escaped: a killed prey is also marked escaped"):
        load_run(d)


def test_members_not_needed_are_never_read(tiny, tmp_path):
    d = _copy(tiny, tmp_path)
    buf = io.BytesIO((d / "trajectory.npz").read_bytes())
    with zipfile.ZipFile(buf, "a") as zf:
        zf.writestr("junk.npy", b"not an array at all")          # foreign: ignored
        zf.writestr("pred_vel.npy", b"\x93NUMPY garbage")          # schema, not needed
    (d / "trajectory.npz").write_bytes(buf.getvalue())
    write_marker(d, "run")  # the archive as its run's own: only the members are at stake
    run = load_run(d, want=())
    assert "junk" not in run.trajectory and "pred_vel" not in run.trajectory
    with pytest.raises(RunDataError, match="pred_vel: not a readable array"):
        load_run(d, want=("pred_vel",))


def test_a_header_is_checked_before_the_data_is_read(tiny, tmp_path):
    d = _copy(tiny, tmp_path)
    # a member declaring a 10^12-element array, holding a few bytes
    hdr = io.BytesIO()
    np.lib.format.write_array_header_1_0(hdr, {"descr": "<f8", "fortran_order": False,
                                               "shape": (10 ** 6, 10 ** 6, 2)})
    buf = io.BytesIO((d / "trajectory.npz").read_bytes())
    with zipfile.ZipFile(buf) as zin:
        members = {n: zin.read(n) for n in zin.namelist()}
    members["prey_pos.npy"] = b"\x93NUMPY\x01\x00" + hdr.getvalue()[8:] + b"\x00" * 16
    out = io.BytesIO()
    with zipfile.ZipFile(out, "w") as zf:
        for n, data in members.items():
            zf.writestr(n, data)
    (d / "trajectory.npz").write_bytes(out.getvalue())
    with pytest.raises(RunDataError, match=r"pred_pos: expected shape|prey_pos: expected shape"):
        load_run(d)


@pytest.mark.parametrize("edit, problem", [
    (lambda s: s.update(killed=-1), r"killed: must be an integer >= 0"),
    (lambda s: s.update(killed=s["killed"] + 1), r"killed \+ escaped \+ alive"),
    (lambda s: s.update(t_end="soon"), r"t_end: must be a finite number"),
    (lambda s: s.update(n_prey=99, alive=s["alive"] + 99 - s["n_prey"]),
     r"n_prey: 99, but the trajectory has 4"),
    (lambda s: s.pop("end_reason"), r"end_reason: missing"),
    (lambda s: s.update(seed=True), r"seed: must be an integer"),
])
def test_a_wrong_summary_is_named(tiny, tmp_path, edit, problem):
    d = _copy(tiny, tmp_path)
    s = json.loads((d / "summary.json").read_text())
    edit(s)
    (d / "summary.json").write_text(json.dumps(s))
    with pytest.raises(RunDataError, match=problem):
        load_run(d)


def test_non_strict_json_is_refused(tiny, tmp_path):
    d = _copy(tiny, tmp_path)
    (d / "summary.json").write_text((d / "summary.json").read_text()
                                    .replace('"t_end": ', '"t_end": NaN, "x": '))
    with pytest.raises(RunDataError, match="summary.json: not readable JSON .*NaN"):
        load_run(d)


# -- a sweep's table against its manifest -----------------------------------------------

def _with_rows(tiny_sweep_dir, tmp_path, edit):
    from baitball.sweep.store import JOURNAL
    d = tmp_path / "sw"
    shutil.copytree(tiny_sweep_dir, d)
    rows = [json.loads(x) for x in (d / JOURNAL).read_text().splitlines()]
    edit(rows)
    (d / JOURNAL).write_text("".join(json.dumps(r) + "\n" for r in rows))
    return d


@pytest.mark.parametrize("edit, problem", [
    (lambda rows: rows[1].update(seed=rows[1]["seed"] + 1), r"line 2: run \d has seed"),
    (lambda rows: rows.append(dict(rows[0], run=99)), r"line 5: run 99 is not in this sweep"),
    (lambda rows: rows[0].update(point=1), r"line 1: run 0 is point 0, replicate 0"),
    (lambda rows: rows[2].update({"predators.lambda": 7.0}), r"line 3: run \d: predators.lambda"),
    (lambda rows: rows[3].update(killed=-4), r"line 4: killed: must be an integer >= 0"),
])
def test_report_refuses_a_foreign_or_damaged_row(tiny_sweep_dir, tmp_path, edit, problem):
    from baitball.sweep.store import read_manifest, read_runs
    d = _with_rows(tiny_sweep_dir, tmp_path, edit)
    with pytest.raises(StoreError, match=problem):
        read_runs(d, read_manifest(d))
    # the original is fine
    assert len(read_runs(tiny_sweep_dir, read_manifest(tiny_sweep_dir))) == 4


def test_a_mangled_manifest_is_refused(tiny_sweep_dir, tmp_path):
    from baitball.sweep.store import MANIFEST, read_manifest
    d = tmp_path / "sw"
    shutil.copytree(tiny_sweep_dir, d)
    m = json.loads((d / MANIFEST).read_text())
    m["n_runs"] = "four"
    (d / MANIFEST).write_text(json.dumps(m))
    with pytest.raises(StoreError, match="manifest.json: n_runs: must be an integer"):
        read_manifest(d)
