"""``NUMBA_DISABLE_JIT=1`` runs the same functions as plain Python, with the same result."""

from __future__ import annotations

import os
import subprocess
import sys

import pytest

SCRIPT = """
import hashlib, sys
from baitball.config import load_config
from baitball.engine import init, step
cfg = load_config("paper", overrides=[f"sim.mode={sys.argv[1]}", "vehicle.h=0.05"])
eng, st = init(cfg, [3, 4])
h = hashlib.sha256()
for _ in range(3):
    st = step(eng, st)
    for k, a in sorted(st.arrays().items()):
        h.update(a.tobytes())
print(h.hexdigest())
"""


def _digest(mode, jit):
    env = dict(os.environ, NUMBA_DISABLE_JIT="0" if jit else "1")
    r = subprocess.run([sys.executable, "-W", "ignore", "-c", SCRIPT, mode], env=env,
                       capture_output=True, text=True, timeout=600)
    assert r.returncode == 0, r.stderr
    return r.stdout.strip()


@pytest.mark.parametrize("mode", ["point-mass", "unicycle"])
def test_plain_python_gives_the_compiled_result(mode):
    assert _digest(mode, jit=False) == _digest(mode, jit=True)
