"""Bounded inputs: every bomb is refused with one line, status 2, in bounded memory and time.

Each case runs the real command line in a subprocess under an address-space limit of
:data:`LIMIT_AS` (so that a reader that allocates what a small file claims fails there,
not on the machine) and a wall-clock limit of :data:`LIMIT_S`; the child's peak resident
memory (``ru_maxrss`` of ``wait4``) must stay under :data:`LIMIT_RSS`. The bombs are made
here: small files that stand for gigabytes (a zip of zeros, YAML aliases), work that
would never end (a field that cannot be placed, a track or a clip of millions of steps).
"""

from __future__ import annotations

import os
import resource
import signal
import subprocess
import sys
import tempfile
import threading
import time
import zipfile
from pathlib import Path

import numpy as np
import pytest
import torch

pytestmark = pytest.mark.slow

SRC = Path(__file__).resolve().parents[2] / "src"
LIMIT_AS = 2 << 30
LIMIT_RSS = 2 << 30
LIMIT_S = 60


def _limits():
    resource.setrlimit(resource.RLIMIT_AS, (LIMIT_AS, LIMIT_AS))


def bounded(*argv: str, code: str | None = None, cwd=None):
    """``baitball ARGV`` (or ``python -c CODE``) under the limits: (status, stdout,
    stderr, peak RSS in bytes, seconds)."""
    env = {**os.environ, "PYTHONPATH": str(SRC), "BAITBALL_PROGRESS_DELAY": "1e9"}
    cmd = [sys.executable, "-c", code] if code else [sys.executable, "-m", "baitball.cli",
                                                     *map(str, argv)]
    t0 = time.monotonic()
    with open(os.devnull, "rb") as stdin, tempfile.TemporaryFile("w+") as fo, \
            tempfile.TemporaryFile("w+") as fe:
        p = subprocess.Popen(cmd, stdin=stdin, stdout=fo, stderr=fe, env=env, cwd=cwd,
                             preexec_fn=_limits, text=True)
        late = threading.Timer(LIMIT_S, p.send_signal, (signal.SIGKILL,))
        late.start()
        # wait4: this child's own peak resident memory
        _, status, usage = os.wait4(p.pid, 0)
        late.cancel()
        p.returncode = code = os.waitstatus_to_exitcode(status)
        seconds = time.monotonic() - t0
        if code == -signal.SIGKILL and seconds >= LIMIT_S:
            pytest.fail(f"{argv or code!r}: no answer in {LIMIT_S} s")
        fo.seek(0)
        fe.seek(0)
        out, err = fo.read(), fe.read()
    return code, out, err, usage.ru_maxrss * 1024, seconds


def refused(result, *words):
    """Status 2, one line on stderr naming ``words``, no traceback, bounded."""
    code, out, err, rss, seconds = result
    lines = err.splitlines()
    assert code == 2, err[-2000:]
    assert len(lines) == 1 and lines[0].startswith("baitball"), err[-2000:]
    assert "Traceback" not in err and "internal error" not in err
    assert "out of memory" not in err, err  # refused by a bound, not by the limit
    for w in words:
        assert w in lines[0], lines[0]
    assert rss < LIMIT_RSS and seconds < LIMIT_S
    return lines[0]


def _zeros(f, nbytes: int) -> None:
    block = bytes(1 << 24)
    while nbytes > 0:
        f.write(block[:min(nbytes, len(block))])
        nbytes -= len(block)


def _zeros_member(zf: zipfile.ZipFile, name: str, shape, dtype) -> None:
    """A .npy member of ``shape`` zeros, streamed (deflate makes a GB of them a MB)."""
    dtype = np.dtype(dtype)
    with zf.open(name, "w", force_zip64=True) as f:
        np.lib.format.write_array_header_1_0(
            f, {"descr": np.lib.format.dtype_to_descr(dtype), "fortran_order": False,
                "shape": tuple(shape)})
        _zeros(f, int(np.prod(shape)) * dtype.itemsize)


@pytest.fixture(scope="module")
def run_dir(tmp_path_factory):
    """A real 20 s run of the paper's team (16 prey, 6 predators)."""
    d = tmp_path_factory.mktemp("bounds") / "run"
    r = subprocess.run([sys.executable, "-m", "baitball.cli", "run", "--set", "sim.t_max=20",
                        "--no-plots", "--quiet", "--out", str(d)],
                       env={**os.environ, "PYTHONPATH": str(SRC)}, capture_output=True,
                       text=True, timeout=600)
    assert r.returncode == 0, r.stderr
    return d


# -- policy files -------------------------------------------------------------------------

def _policy(tmp_path, name, meta=None, weights=None, extra_member=None):
    from baitball.learning.policy import FORMAT, shipped
    base = torch.load(shipped()["evade"], weights_only=True)
    path = tmp_path / name
    torch.save({"format": FORMAT, "meta": {**base["meta"], **(meta or {})},
                "weights": weights if weights is not None else base["weights"]}, path)
    return path


def test_a_policy_asking_for_a_huge_network_is_refused_by_its_metadata(tmp_path):
    # 40 GB of weights from a 31 kB file: hidden layers of 100,000 units
    p = _policy(tmp_path, "wide.pt", meta={"hidden": [100_000, 100_000]})
    assert p.stat().st_size < 100_000
    refused(bounded("evaluate", p, "--episodes", "1", "--out", tmp_path / "e.json"),
            "wide.pt", "hidden")


def test_a_zip_bomb_policy_is_refused_by_its_sizes(tmp_path):
    # the first storage of the weights replaced by 2 GiB of deflated zeros (9 MB)
    from baitball.learning.policy import shipped
    p = tmp_path / "bomb.pt"
    with zipfile.ZipFile(shipped()["evade"]) as src, \
            zipfile.ZipFile(p, "w", zipfile.ZIP_DEFLATED, compresslevel=1) as out:
        for info in src.infolist():
            if info.filename.endswith("data/0"):
                with out.open(info.filename, "w", force_zip64=True) as f:
                    _zeros(f, 2 << 30)
                continue
            out.writestr(info.filename, src.read(info))
    assert p.stat().st_size < 16 << 20
    refused(bounded("evaluate", p, "--episodes", "1", "--out", tmp_path / "e.json"),
            "bomb.pt", "MB")


# -- configuration and sweep files ----------------------------------------------------------

def test_a_yaml_of_aliased_polygons_is_refused_before_it_is_built(tmp_path):
    # 10,000 obstacles of 999 vertices each from one aliased polygon: 10 M points
    pts = ", ".join(f"[{1 + 0.001 * (i % 7)}, {1 + 0.0001 * i}]" for i in range(999))
    text = (f"p: &p [{pts}]\no: &o {{kind: polygon, points: *p}}\n"
            "world:\n  obstacles: [" + ", ".join(["*o"] * 10_000) + "]\n")
    f = tmp_path / "polygons.yaml"
    f.write_text(text)
    assert f.stat().st_size < 120_000
    refused(bounded("run", "--config", f, "--out", tmp_path / "out"),
            "polygons.yaml", "aliases")


def test_a_sweep_spec_that_expands_by_aliases_is_refused(tmp_path):
    text = "a0: &a0 [1, 2, 3, 4, 5, 6, 7, 8, 9, 10]\n"
    for i in range(1, 8):
        text += f"a{i}: &a{i} [" + ", ".join([f"*a{i - 1}"] * 10) + "]\n"
    f = tmp_path / "spec.yaml"
    f.write_text("seeds: 1\n" + text + "grid: {predators.lambda: *a7}\n")
    refused(bounded("sweep", f, "--dry-run", "--out", tmp_path / "sw"), "spec.yaml",
            "aliases")


def test_an_integer_of_thousands_of_digits_is_one_short_line(tmp_path):
    big = "7" * 5000
    for argv in (("run", "--set", f"prey.count={big}"), ("run", "--seed", big)):
        line = refused(bounded(*argv, "--out", tmp_path / "out"))
        assert len(line) < 300


# -- work that would not end ---------------------------------------------------------------

@pytest.mark.parametrize("overrides, words", [
    # 10,000 discs of radius 0.5 m in a 20 m arena: refused by area, before any try
    (["world.field.count=10000"], ["world.field", "cannot fit"]),
    # room by area for the least discs, but the centres only fit in [-1, 1]^2, where
    # the start grids and the food are: 200,000 tries before, the budget's 2,000 now
    (["world.field.count=1000", "world.field.size=[0.01, 8]",
      "world.field.clearance=0.2"], ["world.field", "tries"]),
])
def test_an_obstacle_field_that_cannot_be_placed_is_refused_in_seconds(tmp_path, overrides,
                                                                       words):
    argv = ["run", "--out", tmp_path / "out"]
    for o in overrides:
        argv += ["--set", o]
    code, out, err, rss, seconds = result = bounded(*argv)
    refused(result, *words)
    assert seconds < 20, seconds


def test_track_of_millions_of_steps_is_refused_up_front(tmp_path):
    # 5 M control steps: some 150 s of work before the limit
    line = refused(bounded("track", "--t-end", "50000", "--dt", "0.01", "--out",
                           tmp_path / "tr"), "--max-steps")
    assert "5e+06" in line


def test_a_gif_of_large_frames_is_refused_before_it_is_drawn(run_dir, tmp_path):
    # 400 frames of 2048 x 2048 px: 1.6 GB of frames held until the GIF is written
    refused(bounded("animate", run_dir, "--size", "2048", "--speed", "0.5", "--out",
                    tmp_path / "clip.gif"), "--size", "mp4")


# -- trajectories and pages -----------------------------------------------------------------

def test_a_trajectory_of_millions_of_frames_is_refused_by_its_headers(run_dir, tmp_path):
    # 4 M frames of the paper's team (1.6 GB in memory) in a few MB of zeros
    d = tmp_path / "bomb"
    d.mkdir()
    for name in ("summary.json", "config.yaml"):
        (d / name).write_bytes((run_dir / name).read_bytes())
    T, N, P = 4_000_000, 16, 6
    # what view, plot and animate need (REQUIRED, the figures', the centre estimates)
    shapes = {"t": ((T,), np.float64), "prey_pos": ((T, N, 2), np.float64),
              "pred_pos": ((T, P, 2), np.float64), "prey_alive": ((T, N), np.bool_),
              "prey_escaped": ((T, N), np.bool_), "pred_state": ((T, P), np.int8),
              "food_est_error": ((T,), np.float64), "cog_est_error": ((T,), np.float64),
              "pred_cog_est": ((T, P, 2), np.float64),
              "arena": ((), np.float64), "food": ((2,), np.float64),
              "kill_time": ((N,), np.float64), "escape_time": ((N,), np.float64)}
    with zipfile.ZipFile(d / "trajectory.npz", "w", zipfile.ZIP_DEFLATED,
                         compresslevel=1) as zf:
        for k, (shape, dtype) in shapes.items():
            _zeros_member(zf, f"{k}.npy", shape, dtype)
    assert (d / "trajectory.npz").stat().st_size < 16 << 20
    for argv in (("view", d), ("plot", d, "--quiet"),
                 ("animate", d, "--out", tmp_path / "c.gif", "--quiet")):
        refused(bounded(*argv), "trajectory.npz", "frames")


def test_the_replay_page_is_refused_above_its_size_before_it_is_built(run_dir, monkeypatch):
    from baitball.errors import BudgetError
    from baitball.viz import replay
    from baitball.viz.rundata import load_run
    run = load_run(run_dir)
    need = replay.page_bytes(run)
    html = replay.replay_html(run)
    assert len(html.encode()) <= need  # the bound holds of a real page
    monkeypatch.setattr(replay, "MAX_PAGE_BYTES", need - 1)
    built = []
    monkeypatch.setattr(replay, "replay_data", lambda *a, **k: built.append(1))
    with pytest.raises(BudgetError, match="frames"):
        replay.replay_html(run)
    assert not built


# -- environments ---------------------------------------------------------------------------

def test_an_environment_of_a_huge_observation_is_refused_at_once():
    code = ("from baitball.envs.gym_env import HuntEnv\n"
            "try:\n    HuntEnv(k_prey=10**8)\nexcept ValueError as e:\n    print(e)\n")
    status, out, err, rss, seconds = bounded(code=code)
    assert status == 0, err[-2000:]
    assert "k_prey" in out and "1024" in out
    assert rss < LIMIT_RSS and seconds < LIMIT_S


# -- tables that never end ----------------------------------------------------------------

def _endless(path: Path, kind: str) -> None:
    """``path`` as a FIFO nobody writes, ``/dev/zero``, or a sparse file of 300 MB."""
    path.unlink(missing_ok=True)
    if kind == "fifo":
        os.mkfifo(path)
    elif kind == "zero":
        path.symlink_to("/dev/zero")
    else:
        with open(path, "wb") as f:
            f.truncate(300 << 20)


@pytest.mark.parametrize("kind", ["fifo", "zero", "huge"])
@pytest.mark.parametrize("command,member", [
    ("report", "manifest.json"), ("report", "runs.jsonl"),
    ("sweep", "manifest.json"), ("sweep", "runs.jsonl")])
def test_a_sweep_table_that_never_ends_is_refused(tiny_sweep_dir, tmp_path, command,
                                                  member, kind):
    import shutil
    d = tmp_path / "sweep"
    shutil.copytree(tiny_sweep_dir, d)
    _endless(d / member, kind)
    argv = (["report", d, "--out", tmp_path / "report", "--no-plots"] if command == "report"
            else ["sweep", tiny_sweep_dir.parent / "s.yaml", "--out", d, "--resume",
                  "--quiet"])
    line = refused(bounded(*argv), str(d))
    # refused as what it is, or taken for a missing file (a device is no manifest)
    assert ("too large" if kind == "huge" else "not a regular file") in line \
        or f"has no {member}" in line, line


@pytest.mark.parametrize("kind", ["zero", "huge"])
def test_a_tracking_table_that_never_ends_is_refused(tmp_path, kind):
    d = tmp_path / "track"
    assert bounded("track", "--out", d, "--t-end", "1")[0] == 0
    _endless(d / "tracking.csv", kind)
    line = refused(bounded("plot", d), str(d))
    assert "too large" in line if kind == "huge" else "has no trajectory.npz" in line, line
