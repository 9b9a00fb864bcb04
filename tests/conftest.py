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
