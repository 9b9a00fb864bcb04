"""The first run compiles on two cores: the helper's kernels are the ones the step loads.

Each case compiles the kernels from an empty cache in a fresh process (10-20 s).
"""

from __future__ import annotations

import json
import os
import subprocess
import sys

import pytest

pytestmark = pytest.mark.slow

COLD_RUN = """
import json, sys
from baitball.config import load_config
from baitball.engine import Runner, batch, init, kernel, neighbours
cfg = load_config("paper", overrides=[f"sim.mode={sys.argv[1]}"])
eng, st = init(cfg, [0])
run = Runner(eng, st)
for _ in range(3):
    run.step()
print(json.dumps({
    "structures_compiled": sum(neighbours.structures.stats.cache_misses.values()),
    "advance_compiled": sum(kernel.advance_episode.stats.cache_misses.values()),
    "advance_loaded": sum(kernel.advance_episode.stats.cache_hits.values()),
    "entry_signatures": len(batch._fast.signatures),
    "decide_signatures": len(kernel.decide_episode.signatures),
}))
"""

SIGNATURES = """
import json, sys, numpy as np
from numba.core.registry import CPUDispatcher
import baitball.engine as E
from baitball.engine import warm, kernel, batch, layout, neighbours
from baitball.models import (control, dynamics, estimation, events, food, obstacles, predators,
                             prey, spacing, vec)
from baitball.config import load_config
E._ANNOUNCED.append(True)  # no warm-up of its own: this process plays one side
if sys.argv[1] == "helper":
    warm._helper("unicycle")
else:
    eng, st = E.init(load_config("paper"), [0])
    g = layout.groups(st)
    warm._compile(kernel.decide_episode, 0, eng._params, eng._world, st.n_prey,
                  st.mode.shape[1], g, g, batch._NO_LISTS,
                  kernel.draws(eng._params, st.n_prey, st.mode.shape[1], batch._NO_LISTS,
                               np.zeros(1)))
out = {}
for mod in (kernel, batch, neighbours, control, dynamics, estimation, events, food, obstacles,
            predators, prey, spacing, vec):
    for name, f in vars(mod).items():
        if isinstance(f, CPUDispatcher) and f.__module__ == mod.__name__ and f.signatures:
            out[f"{mod.__name__}.{name}"] = sorted(map(str, f.signatures))
print(json.dumps(out))
"""


def _python(code, args, cache):
    env = dict(os.environ, NUMBA_CACHE_DIR=str(cache))
    r = subprocess.run([sys.executable, "-W", "ignore", "-c", code, *args], env=env,
                       capture_output=True, text=True, timeout=600)
    assert r.returncode == 0, r.stderr
    return json.loads(r.stdout.strip().splitlines()[-1])


@pytest.mark.parametrize("mode", ["unicycle", "point-mass"])
def test_the_step_loads_what_the_helper_compiled(mode, tmp_path):
    got = _python(COLD_RUN, [mode], tmp_path)
    assert got["structures_compiled"] == 0
    assert got["advance_compiled"] == 0 and got["advance_loaded"] >= 1
    # compiled once, for the types warm.py gave it: the step's own; one entry point
    assert got["decide_signatures"] == 1 and got["entry_signatures"] == 1


def test_both_sides_compile_a_shared_behaviour_for_the_same_types(tmp_path):
    # numba's cache is safe for two writers of one function only with the same types
    helper = _python(SIGNATURES, ["helper"], tmp_path / "a")
    main = _python(SIGNATURES, ["main"], tmp_path / "b")
    shared = set(helper) & set(main)
    assert shared, "the two sides share no behaviour: the test no longer tests anything"
    assert {f: helper[f] for f in shared} == {f: main[f] for f in shared}
