"""A sweep SIGKILLed mid-way and resumed: every run exactly once, rows as uninterrupted."""

import json
import os
import signal
import subprocess
import sys
import textwrap
import time
from pathlib import Path

from baitball.sweep.runner import run_sweep
from baitball.sweep.spec import parse_spec
from baitball.sweep.store import JOURNAL, PARQUET, read_rows

BIN = Path(sys.executable).parent
SPEC = """
    base:
      set: {sim.mode: point-mass, sim.t_max: 30}
    grid:
      predators.count: [4, 6]
      prey.weights: [uniform, metropolis]
    seeds: 6
    root_seed: 3
"""


def children(pid):
    """Direct children of ``pid`` (Linux /proc)."""
    kids = []
    for task in Path(f"/proc/{pid}/task").iterdir():
        kids += [int(c) for c in (task / "children").read_text().split()]
    return kids


def alive(pid):
    try:
        stat = Path(f"/proc/{pid}/stat").read_text()
    except FileNotFoundError:
        return False
    return stat.rsplit(")", 1)[1].split()[0] != "Z"


def raw_runs(out):
    return [json.loads(x)["run"] for x in (out / JOURNAL).read_bytes().splitlines()
            if x.endswith(b"}")]


def test_sigkill_then_resume(tmp_path):
    spec_file = tmp_path / "spec.yaml"
    spec_file.write_text(textwrap.dedent(SPEC))
    out = tmp_path / "sweep"
    cmd = [str(BIN / "baitball"), "sweep", str(spec_file), "--out", str(out),
           "--workers", "2", "--batch", "1", "--quiet"]
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    workers = []
    try:
        deadline = time.monotonic() + 120
        while not ((out / JOURNAL).exists() and len(raw_runs(out)) >= 4):
            assert proc.poll() is None, proc.communicate()
            assert time.monotonic() < deadline
            time.sleep(0.02)
        workers = children(proc.pid)
        os.kill(proc.pid, signal.SIGKILL)
        proc.wait(timeout=10)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
    assert proc.returncode == -signal.SIGKILL
    done = raw_runs(out)
    assert 4 <= len(done) < 24 and len(set(done)) == len(done)
    assert not (out / PARQUET).exists()  # written only once a sweep completes

    # the orphaned worker processes notice and exit by themselves
    assert len(workers) >= 2
    deadline = time.monotonic() + 15
    while any(alive(w) for w in workers) and time.monotonic() < deadline:
        time.sleep(0.1)
    left = [w for w in workers if alive(w)]
    for w in left:
        os.kill(w, signal.SIGKILL)
    assert not left, "worker processes outlived the killed sweep"

    # a write cut mid-line, as a kill or a crash can leave it
    with open(out / JOURNAL, "ab") as f:
        f.write(b'{"run":23,"point":3,"replica')

    res = subprocess.run(cmd, capture_output=True, text=True, timeout=60)
    assert res.returncode == 2 and "--resume" in res.stderr  # refused without --resume
    resume = [c for c in cmd if c not in ("--batch", "1")] + ["--resume"]  # other batches
    res = subprocess.run(resume, capture_output=True, text=True, timeout=240)
    assert res.returncode == 0, res.stderr
    assert f"24/24 runs ({24 - len(done)} new" in res.stdout
    lines = (out / JOURNAL).read_bytes().splitlines()
    assert len(lines) == 24
    assert sorted(json.loads(x)["run"] for x in lines) == list(range(24))  # each once

    ref = tmp_path / "uninterrupted"
    run_sweep(parse_spec(spec_file), ref, workers=1, quiet=True)
    assert read_rows(out) == read_rows(ref)
    assert (out / PARQUET).exists()
