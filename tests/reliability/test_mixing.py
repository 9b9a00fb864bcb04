"""Readers that cannot mix: a reader takes the run's lock (shared), the files of a run
directory are of one run (the marker's run id and fingerprints, the configuration's team
sizes and arena against the trajectory), and a sweep's rows are of one version."""

from __future__ import annotations

import json
import shutil
import subprocess
import sys
import textwrap
import time

import pytest
import yaml

from baitball.errors import BusyError, RunDataError, StoreError
from baitball.storage import MARKER, DirLock
from baitball.viz.rundata import load_run

SHORT = ["--set", "sim.mode=point-mass", "--set", "sim.t_max=3", "--set", "predators.count=2",
         "--quiet", "--no-plots"]


def bb(*args, timeout=300):
    p = subprocess.run([sys.executable, "-m", "baitball.cli", *map(str, args)],
                       capture_output=True, text=True, timeout=timeout)
    return p.returncode, p.stdout, p.stderr


@pytest.fixture(scope="module")
def two_runs(tmp_path_factory):
    """Two real runs of the same team sizes (4 prey): seed 1, and seed 2 with another
    predator gain (so that every file differs)."""
    root = tmp_path_factory.mktemp("mixing")
    for seed, gain in ((1, "1.0"), (2, "1.3")):
        rc, _, err = bb("run", *SHORT, "--set", "prey.count=4", "--set",
                        f"predators.lambda={gain}", "--seed", seed, "--out", root / f"r{seed}")
        assert rc == 0, err
    return root / "r1", root / "r2"


def _hold(target, shared, ready):
    code = textwrap.dedent(f"""
        import sys
        from baitball.storage import DirLock
        with DirLock({str(target)!r}, "run", shared={shared}):
            open({str(ready)!r}, "w").close()
            sys.stdin.read()
    """)
    p = subprocess.Popen([sys.executable, "-c", code], stdin=subprocess.PIPE)
    deadline = time.time() + 60
    while not ready.exists():
        assert p.poll() is None and time.time() < deadline, "the holder never started"
        time.sleep(0.02)
    return p


@pytest.mark.slow
def test_a_reader_writing_elsewhere_waits_for_no_writer(two_runs, tmp_path):
    """`view RUN --out elsewhere` while a run rewrites RUN: refused, not a page of two
    runs."""
    run = tmp_path / "run"
    shutil.copytree(two_runs[0], run)
    holder = _hold(run, False, tmp_path / "ready")
    try:
        rc, out, err = bb("view", run, "--out", tmp_path / "elsewhere.html")
    finally:
        holder.stdin.close()
        holder.wait(timeout=30)
    assert rc == 1 and out == "" and len(err.splitlines()) == 1, err
    assert f"in use by baitball run (pid {holder.pid}" in err
    assert not (tmp_path / "elsewhere.html").exists()
    # once the writer is gone the reader reads, and leaves no lock behind
    assert bb("view", run, "--out", tmp_path / "elsewhere.html")[0] == 0
    assert not (tmp_path / ".run.lock").exists()


def test_readers_share_and_a_writer_waits_for_them(tmp_path):
    target = tmp_path / "run"
    target.mkdir()
    holder = _hold(target, True, tmp_path / "ready")
    try:
        with DirLock(target, "view", shared=True):       # readers together
            pass
        with pytest.raises(BusyError, match="in use by"):
            DirLock(target, "run").acquire()               # a writer: not while read
    finally:
        holder.stdin.close()
        holder.wait(timeout=30)
    with DirLock(target, "run"):
        pass


@pytest.mark.slow
@pytest.mark.parametrize("name", ["summary.json", "trajectory.npz", "config.yaml"])
def test_a_file_of_another_run_is_refused(two_runs, tmp_path, name):
    run = tmp_path / "run"
    shutil.copytree(two_runs[0], run)
    shutil.copy2(two_runs[1] / name, run / name)   # same team sizes: only the id differs
    marker = json.loads((run / MARKER).read_text())
    with pytest.raises(RunDataError, match=f"{name}: not the file of run "
                       f"{marker['run_id']}.*different runs"):
        load_run(run)
    rc, out, err = bb("view", run, "--out", tmp_path / "page.html")
    assert rc == 2 and len(err.splitlines()) == 1 and "different runs" in err, err
    assert not (tmp_path / "page.html").exists()


@pytest.mark.slow
@pytest.mark.parametrize("key, value, problem", [
    ("prey", {"count": 6}, "prey.count: 6, but the trajectory has 4"),
    ("sim", {"arena": 12.0}, "sim.arena: 12, but the trajectory's is 10"),
])
def test_a_config_that_is_not_the_trajectorys_is_refused(two_runs, tmp_path, key, value,
                                                         problem):
    """Checked without the marker too: a hand-made directory names its mismatch."""
    run = tmp_path / "run"
    shutil.copytree(two_runs[0], run)
    (run / MARKER).unlink()
    cfg = yaml.safe_load((run / "config.yaml").read_text())
    cfg[key].update(value)
    (run / "config.yaml").write_text(yaml.safe_dump(cfg))
    with pytest.raises(RunDataError, match=problem):
        load_run(run)


# -- a sweep's rows of one version ------------------------------------------------------

def _sweep_copy(tiny_sweep_dir, tmp_path, line=1, version="0.0.1"):
    d = tmp_path / "sw"
    shutil.copytree(tiny_sweep_dir, d)
    rows = [json.loads(x) for x in (d / "runs.jsonl").read_text().splitlines()]
    rows[line]["version"] = version
    (d / "runs.jsonl").write_text("".join(json.dumps(r) + "\n" for r in rows))
    return d


def test_report_refuses_a_row_of_another_version(tiny_sweep_dir, tmp_path):
    from baitball.sweep.store import read_manifest, read_runs
    d = _sweep_copy(tiny_sweep_dir, tmp_path)
    with pytest.raises(StoreError, match=r"line 2: run \d was written by baitball '0.0.1'"):
        read_runs(d, read_manifest(d))


@pytest.mark.slow
def test_resume_refuses_a_row_of_another_version(tiny_sweep_dir, tmp_path):
    d = _sweep_copy(tiny_sweep_dir, tmp_path, line=0)
    spec = tiny_sweep_dir.parent / "s.yaml"
    before = (d / "runs.jsonl").read_bytes()
    rc, out, err = bb("sweep", spec, "--out", d, "--resume", "--workers", "1", "--quiet")
    assert rc == 2 and len(err.splitlines()) == 1, err
    assert "written by baitball 0.0.1" in err and "mix versions" in err
    assert (d / "runs.jsonl").read_bytes() == before


@pytest.mark.parametrize("edit, problem", [
    (lambda m: m["keys"].append(m["keys"][0]), "keys: a key is swept twice"),
    (lambda m: m.update(random_keys=list(m["grid_keys"])),
     "keys: a key is both on the grid and drawn at random"),
])
def test_a_manifest_sweeping_a_key_twice_is_refused(tiny_sweep_dir, tmp_path, edit, problem):
    from baitball.sweep.store import MANIFEST, read_manifest
    d = tmp_path / "sw"
    shutil.copytree(tiny_sweep_dir, d)
    m = json.loads((d / MANIFEST).read_text())
    edit(m)
    (d / MANIFEST).write_text(json.dumps(m))
    with pytest.raises(StoreError, match=problem):
        read_manifest(d)


def test_a_manifest_sweeping_a_key_twice_is_never_written(tiny_sweep_dir, tmp_path):
    from baitball.sweep.store import MANIFEST, write_manifest
    m = json.loads((tiny_sweep_dir / MANIFEST).read_text())
    m["keys"].append(m["keys"][0])
    with pytest.raises(StoreError, match="keys: a key is swept twice"):
        write_manifest(tmp_path, m)
    assert not (tmp_path / MANIFEST).exists()
