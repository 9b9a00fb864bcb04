"""A run is a transaction: killed at any moment it leaves the old run or the new one,
whole; a second writer of a run or sweep directory is refused while the first goes on."""

from __future__ import annotations

import json
import random
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from baitball.storage import MARKER

RUN = ["--set", "sim.mode=point-mass", "--set", "sim.t_max=40", "--quiet"]
#: files whose bytes are a function of the configuration and seed (SVGs carry random ids,
#: timing.json the wall time: those only have to be there)
EXACT = (".json", ".npz", ".yaml", ".png")


def _interruptible():
    # A command started from a background job of a non-interactive shell inherits SIGINT
    # ignored, and Python then never raises KeyboardInterrupt: these tests send Ctrl-C
    signal.signal(signal.SIGINT, signal.SIG_DFL)


def bb(*args, **kw):
    return subprocess.Popen([sys.executable, "-m", "baitball.cli", *map(str, args)],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            preexec_fn=_interruptible, **kw)


def finish(p, timeout=300):
    out, err = p.communicate(timeout=timeout)
    return p.returncode, out, err


def signature(d: Path) -> dict:
    """What identifies a run directory: every entry, and the bytes of the exact ones (the
    marker names a run id of its own: it only has to be there)."""
    sig = {}
    for p in sorted(d.rglob("*")):
        rel = str(p.relative_to(d))
        if p.name == MARKER:
            sig[rel] = True
            continue
        exact = p.is_file() and p.suffix in EXACT and p.name != "timing.json"
        sig[rel] = p.read_bytes() if exact else p.is_dir()
    return sig


def wait_for(cond, timeout=120, what="a condition"):
    deadline = time.time() + timeout
    while time.time() < deadline:
        if cond():
            return
        time.sleep(0.02)
    raise AssertionError(f"timed out waiting for {what}")


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    """The old run (seed 0) and the new one (seed 1), each written once, and how long a
    writing run lasts."""
    root = tmp_path_factory.mktemp("tx")
    t0 = time.time()
    for seed in (0, 1):
        code, _, err = finish(bb("run", *RUN, "--seed", seed, "--out", root / f"ref{seed}"))
        assert code == 0, err
    return root, signature(root / "ref0"), signature(root / "ref1"), (time.time() - t0) / 2


def test_sigkill_at_any_moment_leaves_the_old_run_or_the_new_one_whole(runs, tmp_path):
    root, old, new, duration = runs
    assert old != new and set(old) == set(new)
    target = tmp_path / "run"
    rng = random.Random(20260101)
    seen = {"old": 0, "new": 0}
    for attempt in range(10):
        if target.exists():
            shutil.rmtree(target)
        shutil.copytree(root / "ref0", target)
        p = bb("run", *RUN, "--seed", 1, "--out", target)
        time.sleep(rng.uniform(0.2, 1.15) * duration)
        p.send_signal(signal.SIGKILL)
        p.wait(timeout=60)
        got = signature(target)
        assert got in (old, new), f"attempt {attempt}: a mixture of two runs"
        seen["old" if got == old else "new"] += 1
    if not seen["new"]:
        # a loaded machine stretches the runs past the random moments: aim at the switch
        # itself, the moment the marker in place names the new run's id
        shutil.rmtree(target)
        shutil.copytree(root / "ref0", target)
        old_id = json.loads((target / MARKER).read_text())["run_id"]
        p = bb("run", *RUN, "--seed", 1, "--out", target)

        def switched():
            try:
                return json.loads((target / MARKER).read_text())["run_id"] != old_id
            except (OSError, ValueError):
                return False

        wait_for(lambda: switched() or p.poll() is not None, timeout=600, what="the switch")
        p.send_signal(signal.SIGKILL)
        p.wait(timeout=60)
        got = signature(target)
        assert got in (old, new), "killed at the switch: a mixture of two runs"
        seen["old" if got == old else "new"] += 1
    assert seen["old"] and seen["new"], seen  # killed both before and after the switch
    # what a killed writer left (a staging directory, a lock) does not stop the next one
    code, _, err = finish(bb("run", *RUN, "--seed", 1, "--out", target))
    assert code == 0, err
    assert signature(target) == new
    assert sorted(p.name for p in tmp_path.iterdir()) == ["run"]


def test_a_second_writer_of_a_run_directory_is_refused_in_one_line(runs, tmp_path):
    root, old, new, _ = runs
    target = tmp_path / "run"
    shutil.copytree(root / "ref0", target)
    # a writer busy for some seconds (some 100,000 steps of 1 ms), and the other four
    # started at once while it holds the lock
    first = bb("run", "--set", "sim.mode=point-mass", "--set", "sim.t_max=300", "--set",
               "sim.dt=0.001", "--quiet", "--seed", 1, "--out", target)
    wait_for(lambda: (tmp_path / ".run.lock").exists() or first.poll() is not None,
             what="the first writer's lock")
    assert first.poll() is None, "the first writer ended before the others could start"
    others = [bb(*argv) for argv in (["run", *RUN, "--seed", 2, "--out", target],
                                     ["plot", target], ["view", target],
                                     ["animate", target, "--fps", 1])]
    for p in others:
        code, out, err = finish(p)
        assert code == 1 and out == "", err
        assert err.splitlines() == [err.strip()] and "Traceback" not in err
        assert f"in use by baitball run (pid {first.pid} on " in err, err
    code, _, err = finish(first)
    assert code == 0, err
    assert json.loads((target / "summary.json").read_text())["seed"] == 1


# long enough (some 10 s on one core) that the first sweep still runs when the second,
# a second process to start, asks for its lock
RUNS = 400
SPEC = f"""\
base: {{set: {{sim.mode: point-mass, sim.t_max: 6, prey.count: 4, predators.count: 2}}}}
seeds: {RUNS}
root_seed: 3
"""


def _rows(d: Path) -> list[int]:
    path = d / "runs.jsonl"
    if not path.exists():
        return []
    return [json.loads(x)["run"] for x in path.read_bytes().splitlines() if x.endswith(b"}")]


def test_two_resumes_of_one_sweep_one_proceeds_and_each_run_is_written_once(tmp_path):
    spec = tmp_path / "spec.yaml"
    spec.write_text(SPEC)
    out = tmp_path / "sweep"
    first = bb("sweep", spec, "--out", out, "--workers", 1, "--batch", 1, "--quiet")
    wait_for(lambda: len(_rows(out)) >= 2 or first.poll() is not None, what="the first rows")
    assert first.poll() is None, "the first sweep ended before the second could start"
    second = bb("sweep", spec, "--out", out, "--resume", "--workers", 1, "--quiet")
    code, out2, err = finish(second)
    assert code == 1 and out2 == "", err
    assert err.splitlines() == [err.strip()]
    assert f"in use by baitball sweep (pid {first.pid} on " in err, err
    code, _, err = finish(first)
    assert code == 0, err
    assert sorted(_rows(out)) == list(range(RUNS))        # each run once
    code, stdout, err = finish(bb("sweep", spec, "--out", out, "--resume", "--quiet"))
    assert code == 0 and stdout.startswith(f"{RUNS}/{RUNS} runs (0 new"), err
    assert sorted(_rows(out)) == list(range(RUNS))


def test_a_sweep_of_a_billion_seeds_writes_rows_at_once(tmp_path):
    spec = tmp_path / "spec.yaml"
    spec.write_text(SPEC.replace(f"seeds: {RUNS}", "seeds: 1000000000"))
    out = tmp_path / "sweep"
    p = bb("sweep", spec, "--out", out, "--workers", 1, "--batch", 1, "--quiet")
    try:
        # rows within minutes, not after a billion seeds; the margin is for a worker that
        # compiles the kernels first (a minute and more on a busy 2-core machine)
        wait_for(lambda: len(_rows(out)) >= 3 or p.poll() is not None, timeout=300,
                 what="the first rows of a billion-run sweep")
        assert p.poll() is None, finish(p)[2]
    finally:
        p.send_signal(signal.SIGINT)
        code, _, err = finish(p, timeout=60)
    assert code == 130, err
    manifest = json.loads((out / "manifest.json").read_text())
    assert manifest["n_runs"] == 10 ** 9 and "seeds" not in manifest
    assert (out / "manifest.json").stat().st_size < 100_000
    assert _rows(out)[:3] == [0, 1, 2]
    assert not (tmp_path / ".sweep.lock").exists()  # released on the interrupt
