"""Marks the slow parts of the suite, so ``pytest -m "not slow"`` (``make test-quick``)
stays short: the property-based suite, the end-to-end runs of the CLI (Dask, worker
kills, the browser, the paper batch, the corpus of bad inputs, one process a case), the
fuzzing of the command line (tests/fuzz), the bench smoke test and the golden cases."""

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
