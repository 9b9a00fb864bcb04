"""The first run's compile and a cached run (``case="compile"``)."""

from __future__ import annotations

import subprocess
import sys
import time


def compile_case(spec):
    """``baitball run --no-plots`` of the paper scenario in a fresh process, with an empty
    kernel cache (it compiles) and again with that cache: the wall times."""
    import os
    import tempfile
    with tempfile.TemporaryDirectory() as tmp:
        env = dict(os.environ, NUMBA_CACHE_DIR=os.path.join(tmp, "cache"))
        cmd = [sys.executable, "-m", "baitball.cli", "run", "--no-plots", "--quiet",
               "--out", os.path.join(tmp, "run")]
        walls = []
        for _ in range(2):
            t0 = time.perf_counter()
            subprocess.run(cmd, env=env, check=True, capture_output=True)
            walls.append(time.perf_counter() - t0)
    return dict(case="compile", cold_s=walls[0], cached_s=walls[1], peak_rss_mb=None,
                note="baitball run --no-plots, paper preset: empty cache, then cached")
