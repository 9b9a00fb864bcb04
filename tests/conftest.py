"""Marks the slow parts of the suite, so ``pytest -m "not slow"`` (``make test-quick``)
stays short: the property-based suite, the end-to-end runs of the CLI (Dask, worker
kills, the browser, the paper batch, the corpus of bad inputs, one process a case), the
fuzzing of the command line (tests/fuzz), the bench smoke test and the golden cases;
elsewhere a few heavier cases carry the mark themselves."""

from __future__ import annotations

from pathlib import Path

import pytest

HERE = Path(__file__).parent
SLOW = [HERE / "property", HERE / "e2e", HERE / "corpus", HERE / "fuzz"]


def pytest_collection_modifyitems(items):
    for item in items:
        path = Path(str(item.fspath))
        if any(path == s or s in path.parents for s in SLOW):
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


#: The disc of :func:`obstacle_run_dir`, half way between prey 0 at (-7.2, -7.2) and
#: prey 1 at (-6.4, -7.2) of the paper's start grid (no jitter): it cuts their link.
BLOCKING_DISC = ((-6.8, -7.2), 0.3)


@pytest.fixture(scope="session")
def obstacle_run_dir(tmp_path_factory):
    """``baitball run`` of a short point-mass paper scenario with obstacles, its figures
    included: a generated field of six and :data:`BLOCKING_DISC`, the prey started
    exactly on their grid. Until the step knows obstacles the vehicles fly through them;
    the drawings do not depend on it."""
    import subprocess
    import sys
    d = tmp_path_factory.getbasetemp() / "viz-obstacle-run"
    if not (d / "frames.png").is_file():      # frames.png is written last
        (x, y), r = BLOCKING_DISC
        r = subprocess.run(
            [sys.executable, "-m", "baitball.cli", "run", "--seed", "0", "--out", str(d),
             "--quiet", "--set", "sim.mode=point-mass", "--set", "sim.t_max=5",
             "--set", "world.field.count=6", "--set", "prey.start.jitter=0",
             "--set", f"world.obstacles=[{{kind: circle, center: [{x}, {y}], radius: {r}}}]"],
            capture_output=True, text=True)
        assert r.returncode == 0, r.stderr
    return d
