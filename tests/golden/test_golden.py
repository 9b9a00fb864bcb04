"""The engine against the golden fingerprints (cases.py, golden.json), on both backends.

Each case's seeds run as one batch, so the batch-equals-singles promise is checked on
the way: a fingerprint is one episode's, whatever batch it ran in. The positions at the
checkpoints of ``POSITIONS`` are checked on every platform (the ``CHAOTIC`` cases' at
the first only); the chains, bit for bit, on the platform that made them (cases.py).
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from cases import (ATOL, BATCH_SEEDS, BATCHES, CASES, CHAOTIC, POSITIONS, SEEDS, config,
                   fingerprints, platform)

from baitball.engine import init, step

_FILE = json.loads((Path(__file__).parent / "golden.json").read_text())
GOLDEN = _FILE["runs"]
#: the chains are compared bit for bit on the platform that made them
SAME_PLATFORM = _FILE["platform"] == platform()


def _compare(name, rows, seeds):
    for s, got in zip(seeds, rows):
        want = GOLDEN[name][str(s)]
        for n, pos in want["positions"].items():
            if not SAME_PLATFORM and name in CHAOTIC and int(n) > min(POSITIONS):
                continue  # its chain holds it on the generating platform
            np.testing.assert_allclose(got["positions"].get(n), pos, rtol=0, atol=ATOL,
                                       err_msg=f"{name}, seed {s}: positions at step {n}")
        if SAME_PLATFORM and got["chain"] != want["chain"]:
            parted = [c for c in sorted(want["checkpoints"], key=int)
                      if got["checkpoints"].get(c) != want["checkpoints"][c]]
            pytest.fail(f"{name}, seed {s}: trajectory differs (first checkpoint off: step "
                        f"{parted[0] if parted else 'after the last'}); golden {want['killed']}"
                        f" kills at t={want['t_end']}, now {got['killed']} at t={got['t_end']}")


BACKENDS = ["fast", "sparse"]


@pytest.mark.slow
@pytest.mark.parametrize("backend", BACKENDS)
@pytest.mark.parametrize("name", list(CASES))
def test_cases_match_the_golden_runs(name, backend):
    rows = fingerprints(init, step, config(CASES[name]), SEEDS, backend=backend)
    _compare(name, rows, SEEDS)


# the sparse backend's batches (12-15 s each) run with the slow tests; the quick lane
# keeps the fast backend's, and tests/engine/test_entries.py holds sparse equal to fast
@pytest.mark.parametrize("backend", ["fast", pytest.param("sparse", marks=pytest.mark.slow)])
@pytest.mark.parametrize("name", list(BATCHES))
def test_batches_of_16_match_the_golden_runs(name, backend):
    rows = fingerprints(init, step, config(BATCHES[name]), BATCH_SEEDS, backend=backend)
    _compare(name, rows, BATCH_SEEDS)
