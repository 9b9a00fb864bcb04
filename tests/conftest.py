"""Marks the slow parts of the suite, so ``pytest -m "not slow"`` (``make test-quick``)
stays short: the property-based suite, the end-to-end runs of the CLI (Dask, worker
kills, the browser, the paper batch, the corpus of bad inputs, one process a case), the
fuzzing of the command line (tests/fuzz), the bench smoke test and the golden cases;
elsewhere a few heavier cases carry the mark themselves, and the tests listed in
``tests/slow.txt`` (each measured at more than half a second) get it here. Under exactly ``-m "not slow"``
those folders are not even collected (nothing of theirs would run).

Before the tests start on pytest-xdist's workers (``-n``; in the controlling process,
before the workers start) the model's kernels are compiled once into numba's on-disk
cache by :data:`WARM` (about 5 s when they are cached already), so the workers load them
instead of each compiling its own copy.
``BAITBALL_TEST_WARM=0`` leaves that out."""

from __future__ import annotations

import os
import subprocess
import sys
import time
from pathlib import Path

import pytest

HERE = Path(__file__).parent
SLOW = [HERE / "property", HERE / "e2e", HERE / "corpus", HERE / "fuzz"]
#: Test functions measured slow (tests/slow.txt: one ``path::name`` a line, # comments)
SLOW_TESTS = {line.strip() for line in (HERE / "slow.txt").read_text().splitlines()
              if line.strip() and not line.startswith("#")}

#: What compiles the kernels the suite steps on one backend (``sys.argv[1]``, one process
#: a backend, both at once: each has its compiled entry point): both modes, one episode
#: and a batch, with and without obstacles, recorded (a few steps each).
WARM = """
import sys
from baitball.config import load_config
from baitball.recorder import simulate
for mode in ("point-mass", "unicycle"):
    for extra in ([], ["world.field.count=3"]):
        cfg = load_config("paper", overrides=[f"sim.mode={mode}", "sim.t_max=0.3", *extra])
        simulate(cfg, [0], backend=sys.argv[1])
        simulate(cfg, [0, 1], backend=sys.argv[1], record=False)
"""


def _in_slow_folder(path: Path) -> bool:
    return any(path == s or s in path.parents for s in SLOW)


def pytest_ignore_collect(collection_path, config):
    if config.getoption("markexpr", "") == "not slow" and _in_slow_folder(collection_path):
        return True
    return None


@pytest.hookimpl(tryfirst=True)  # before pytest-xdist's own, which starts the workers
def pytest_sessionstart(session):
    config = session.config
    if hasattr(config, "workerinput") or os.environ.get("BAITBALL_TEST_WARM") == "0":
        return  # a worker: the controller has warmed the cache
    if config.getoption("collectonly", False) or not getattr(config.option, "numprocesses", 0):
        return  # one process (no -n): it compiles what it needs as it goes
    t0 = time.perf_counter()
    procs = [subprocess.Popen([sys.executable, "-c", WARM, backend], stdout=subprocess.DEVNULL,
                              stderr=subprocess.PIPE, text=True)
             for backend in ("fast", "sparse")]
    for proc in procs:
        err = proc.communicate()[1]
        if proc.returncode != 0:  # the tests will say what is wrong; note it and go on
            print(f"warming numba's cache failed:\n{err[-2000:]}", file=sys.stderr)
    if config.getoption("verbose", 0) >= 0:
        print(f"kernels compiled or loaded in {time.perf_counter() - t0:.1f} s")


def pytest_collection_modifyitems(items):
    for item in items:
        if _in_slow_folder(Path(str(item.fspath))) or item.nodeid.split("[")[0] in SLOW_TESTS:
            item.add_marker(pytest.mark.slow)


@pytest.fixture(scope="session")
def tiny_sweep_dir(tmp_path_factory):
    """A finished sweep of four tiny point-mass runs (two grid points, two seeds each),
    for the tests that read or damage a sweep directory (copy it before changing it)."""
    from baitball.sweep.runner import run_sweep
    from baitball.sweep.spec import parse_spec
    root = tmp_path_factory.mktemp("tinysweep")
    (root / "s.yaml").write_text(
        "base: {set: {sim.mode: point-mass, sim.t_max: 3, prey.count: 3, predators.count: 2}}\n"
        "grid: {predators.lambda: [1.0, 1.3]}\nseeds: 2\n")
    run_sweep(parse_spec(root / "s.yaml"), root / "sweep", workers=1, quiet=True)
    return root / "sweep"


def made_once(tmp_path_factory, name: str, make) -> Path:
    """The folder ``name`` that ``make(folder)`` fills, made once for the whole session,
    pytest-xdist's workers included: they share the controller's temporary folder, the
    first to come makes it under a lock and the others wait for it and reuse it."""
    import fcntl
    base = tmp_path_factory.getbasetemp()
    if os.environ.get("PYTEST_XDIST_WORKER"):
        base = base.parent        # the workers' folders are inside the controller's
    d, done = base / name, base / f"{name}.done"
    with open(base / f"{name}.lock", "w") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX)
        if not done.is_file():
            make(d)
            done.touch()
    return d


def bb_run(d: Path, *args: str) -> None:
    """``baitball run --seed 0 --out d ARGS``, its figures included, in a fresh process."""
    r = subprocess.run([sys.executable, "-m", "baitball.cli", "run", "--seed", "0",
                        "--out", str(d), *args], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr


@pytest.fixture(scope="session")
def paper_run_dir(tmp_path_factory):
    """``baitball run`` of the paper scenario, seed 0, with its figures: one for the whole
    session (tests/viz and the e2e tests of the figures and the replay page)."""
    return made_once(tmp_path_factory, "viz-paper-run", bb_run)


#: The disc of :func:`obstacle_run_dir`, half way between prey 0 at (-7.2, -7.2) and
#: prey 1 at (-6.4, -7.2) of the paper's start grid (no jitter): it cuts their link.
BLOCKING_DISC = ((-6.8, -7.2), 0.3)


@pytest.fixture(scope="session")
def obstacle_run_dir(tmp_path_factory):
    """``baitball run`` of a short point-mass paper scenario with obstacles, its figures
    included: a generated field of six and :data:`BLOCKING_DISC`, the prey started
    exactly on their grid; one for the whole session. Until the step knows obstacles the
    vehicles fly through them; the drawings do not depend on it."""
    (x, y), r = BLOCKING_DISC
    return made_once(tmp_path_factory, "viz-obstacle-run", lambda d: bb_run(
        d, "--quiet", "--set", "sim.mode=point-mass", "--set", "sim.t_max=5",
        "--set", "world.field.count=6", "--set", "prey.start.jitter=0",
        "--set", f"world.obstacles=[{{kind: circle, center: [{x}, {y}], radius: {r}}}]"))
