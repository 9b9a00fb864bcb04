"""`baitball sweep` and `baitball report` from the command line."""

import json
import os
import select
import subprocess
import sys
import textwrap
from pathlib import Path

import pandas as pd
import pytest

from baitball.cli import UsageError
from baitball.sweep.backends import DaskBackend

BIN = Path(sys.executable).parent
SMALL = """
    base:
      set: {sim.mode: point-mass, sim.t_max: 20}
    grid:
      predators.count: [4, 6]
    seeds: 2
    root_seed: 1
"""


def baitball(*args, **kw):
    return subprocess.run([str(BIN / "baitball"), *map(str, args)], capture_output=True,
                          text=True, timeout=240, **kw)


def spec(tmp_path, text, name="spec.yaml"):
    p = tmp_path / name
    p.write_text(textwrap.dedent(text))
    return p


@pytest.mark.parametrize("text, name, words", [
    ("grid: {predators.lamda: [1.0, 1.2]}\nseeds: 2", "s.yaml", ["predators.lamda", "unknown"]),
    ("base: {set: {sim.mdoe: point-mass}}\nseeds: 2", "s.yaml", ["sim.mdoe", "unknown"]),
    ("grid: {}\nseeds: 2", "s.yaml", ["grid", "empty"]),
    ("grid: {prey.count: [8, 16]}\nseeds: -1", "s.yaml", ["seeds", ">= 1"]),
    ("grid: {prey.count: [8, 16]\nseeds: 2", "s.yaml", ["malformed YAML"]),
    ("seeds = [", "s.toml", ["malformed TOML"]),
    ("seeds: 2\ngrid: {prey.r_kill: [0.25, 3.0]}", "s.yaml", ["point 1", "r_kill"]),
])
def test_bad_spec_refused_before_any_run(tmp_path, text, name, words):
    out = tmp_path / "out"
    res = baitball("sweep", spec(tmp_path, text, name), "--out", out)
    assert res.returncode == 2
    assert res.stderr.startswith("baitball sweep: error: ") and res.stderr.count("\n") == 1
    assert "Traceback" not in res.stderr and res.stdout == ""
    for w in words:
        assert w in res.stderr
    assert not out.exists()


def test_usage_errors(tmp_path):
    s = spec(tmp_path, SMALL)
    res = baitball("sweep", s, "--backend", "local", "--scheduler", "tcp://127.0.0.1:1")
    assert res.returncode == 2 and "--scheduler needs --backend dask" in res.stderr
    res = baitball("sweep", s, "--workers", "0")
    assert res.returncode == 2 and "--workers" in res.stderr
    (tmp_path / "file").write_text("")
    res = baitball("sweep", s, "--out", tmp_path / "file")
    assert res.returncode == 2 and "not a directory" in res.stderr
    res = baitball("report", tmp_path)
    assert res.returncode == 2 and "manifest.json" in res.stderr


def test_unreachable_scheduler_is_one_line():
    with pytest.raises(UsageError) as err:
        with DaskBackend(scheduler="tcp://127.0.0.1:9", timeout="1s"):
            pass
    assert "--scheduler tcp://127.0.0.1:9: cannot connect" in str(err.value)
    assert "\n" not in str(err.value)


def test_sweep_then_report(tmp_path):
    out = tmp_path / "sweep"
    res = baitball("sweep", spec(tmp_path, SMALL), "--out", out, "--workers", 1)
    assert res.returncode == 0, res.stderr
    assert res.stderr == ""  # no bar off a terminal
    assert res.stdout.startswith("4/4 runs (4 new") and str(out) in res.stdout
    res = baitball("sweep", tmp_path / "spec.yaml", "--out", out)
    assert res.returncode == 2 and "--resume" in res.stderr and res.stderr.count("\n") == 1

    res = baitball("report", out)
    assert res.returncode == 0, res.stderr
    lines = res.stdout.splitlines()
    assert lines[0].startswith(f"{out}: 4/4 runs, 2 points x 2 seeds")
    assert "kill ratio" in lines[1] and "attacks per kill" in lines[1]
    assert lines[2].startswith("(all)") and lines[3].startswith("predators.count  4")
    table = pd.read_csv(out / "report" / "report.csv")
    assert list(table["key"]) == ["(all)", "predators.count", "predators.count"]
    assert list(table["n"]) == [4, 2, 2]
    runs = pd.read_parquet(out / "runs.parquet")
    assert table["kill_ratio"].iloc[0] == pytest.approx((runs["killed"] / 16).mean())
    png = (out / "report" / "predators.count.png").read_bytes()
    assert png[:4] == b"\x89PNG"

    # any row is one `baitball run` away: same config keys, same seed, same figures
    row = runs.iloc[3]
    res = baitball("run", "--seed", row["seed"], "--set", "sim.mode=point-mass", "--set",
                   "sim.t_max=20", "--set", f"predators.count={row['predators.count']}",
                   "--out", tmp_path / "one")
    assert res.returncode == 0, res.stderr
    one = json.loads((tmp_path / "one" / "summary.json").read_text())
    for key in ("killed", "escaped", "t_end", "attacks", "min_prey_distance"):
        assert one[key] == row[key]
    assert one["kill_times"] == json.loads(row["kill_times"])


def read_pty(fd, proc):
    chunks = []
    while True:
        ready, _, _ = select.select([fd], [], [], 0.2)
        if ready:
            try:
                data = os.read(fd, 4096)
            except OSError:  # EIO: the other side closed
                break
            if not data:
                break
            chunks.append(data)
        elif proc.poll() is not None:
            break
    return b"".join(chunks).decode()


@pytest.mark.parametrize("quiet", [False, True])
def test_progress_bar_on_a_terminal(tmp_path, quiet):
    master, slave = os.openpty()
    cmd = [str(BIN / "baitball"), "sweep", str(spec(tmp_path, SMALL)), "--out",
           str(tmp_path / "out"), "--workers", "1", "--batch", "1"] + (["--quiet"] * quiet)
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=slave, stdin=subprocess.DEVNULL)
    os.close(slave)
    try:
        err = read_pty(master, proc)
        proc.wait(timeout=120)
    finally:
        os.close(master)
    assert proc.returncode == 0
    if quiet:
        assert err == ""
    else:
        assert "sweep 0/4" in err and "ETA" in err and "sweep 4/4" in err
        assert "run/s" in err and err.endswith("\n")
