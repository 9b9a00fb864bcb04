"""Marks the slow parts of the suite, so ``pytest -m "not slow"`` (``make test-quick``)
stays under 90 s on 2 cores: the property-based suite, the end-to-end runs of the CLI
that start a Dask cluster, kill workers or drive a browser, and the golden cases."""

from __future__ import annotations

from pathlib import Path

import pytest

HERE = Path(__file__).parent
SLOW = [HERE / "property", HERE / "e2e" / "test_sweep_dask.py",
        HERE / "e2e" / "test_sweep_kill.py", HERE / "e2e" / "test_viz_browser.py",
        HERE / "e2e" / "test_paper.py"]


def pytest_collection_modifyitems(items):
    for item in items:
        path = Path(str(item.fspath))
        if any(path == s or s in path.parents for s in SLOW):
            item.add_marker(pytest.mark.slow)
