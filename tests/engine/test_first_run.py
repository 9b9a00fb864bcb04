"""The first run compiles on two cores: the helper's kernels are the ones the step loads.

Each case compiles from an empty cache in a fresh process (a minute or two here): one
first run (both modes step through the one entry point it compiles), and the helper alone.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys

import pytest

from baitball.engine import first_run

pytestmark = pytest.mark.slow

SIGNATURES = """
def signatures():
    # the types of every behaviour this process compiled (a function loaded from the
    # cache lists no signatures of the behaviours it calls)
    from numba.core.registry import CPUDispatcher
    from baitball.engine import entries, kernel, neighbours
    from baitball.models import (control, dynamics, estimation, events, food, obstacles,
                                 predators, prey, spacing, planar)
    out = {}
    for mod in (kernel, entries, neighbours, control, dynamics, estimation, events, food,
                obstacles, predators, prey, spacing, planar):
        for name, f in vars(mod).items():
            if isinstance(f, CPUDispatcher) and f.__module__ == mod.__name__ and f.signatures:
                out[f"{mod.__name__}.{name}"] = sorted(map(str, f.signatures))
    return out
"""

COLD_RUN = SIGNATURES + """
import json
from baitball.config import load_config
from baitball.engine import Runner, entries, init, kernel, neighbours
first = {}
for mode in ("unicycle", "point-mass"):
    run = Runner(*init(load_config("paper", overrides=[f"sim.mode={mode}"]), [0]))
    for _ in range(3):
        run.step()
    first = first or signatures()  # the first run's own compiles, the helper's aside
print(json.dumps({
    "structures_compiled": sum(neighbours.structures.stats.cache_misses.values()),
    "advance_compiled": sum(kernel.advance_episode.stats.cache_misses.values()),
    "advance_loaded": sum(kernel.advance_episode.stats.cache_hits.values()),
    "entry_signatures": len(entries._fast.signatures),
    "decide_signatures": len(kernel.decide_episode.signatures),
    "signatures": first,
}))
"""

HELPER = SIGNATURES + first_run.HELPER.format(mode="unicycle") + """
import json
print(json.dumps(signatures()))
"""


def _python(code, args, cache):
    env = dict(os.environ, NUMBA_CACHE_DIR=str(cache))
    r = subprocess.run([sys.executable, "-W", "ignore", "-c", code, *args], env=env,
                       capture_output=True, text=True, timeout=600)
    assert r.returncode == 0, r.stderr
    return json.loads(r.stdout.strip().splitlines()[-1])


def test_the_step_loads_what_the_helper_compiled_and_both_compile_the_same_types(tmp_path):
    got = _python(COLD_RUN, [], tmp_path / "first")
    assert got["structures_compiled"] == 0
    assert got["advance_compiled"] == 0 and got["advance_loaded"] >= 1
    # compiled once, for the types first_run.py gave it, for both modes: one entry point
    assert got["decide_signatures"] == 1 and got["entry_signatures"] == 1
    # numba's cache is safe for two writers of one function only with the same types
    helper, main = _python(HELPER, [], tmp_path / "helper"), got["signatures"]
    shared = set(helper) & set(main)
    assert shared, "the two sides share no behaviour: the test no longer tests anything"
    assert {f: helper[f] for f in shared} == {f: main[f] for f in shared}
