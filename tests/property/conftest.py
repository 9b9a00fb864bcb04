"""Hypothesis profiles of the property-based suite.

The suite runs with a fixed example budget so CI is deterministic and bounded:

``baitball-ci`` (default)
    ``derandomize=True`` (the examples are a function of the test source only, the same
    on every machine and run), ``max_examples`` per test as set in
    :data:`baitball_strategies.BUDGET`, no per-example deadline (a 64 x 64 episode is
    slow on a shared core; time is not a property), no example database, so nothing
    learnt on one machine changes what runs on another.
``baitball-explore``
    Random, 20x the budget, with the example database: for hunting new failures
    locally, e.g. ``BAITBALL_HYPOTHESIS=baitball-explore pytest tests/property``.

The profile is applied per test (``@settings(parent=profile())``), so other hypothesis
tests of the project keep their own settings.
"""

from __future__ import annotations

import sys
from pathlib import Path

from hypothesis import HealthCheck, settings

sys.path.insert(0, str(Path(__file__).parent))

_COMMON = dict(deadline=None, print_blob=True,
               suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])
settings.register_profile("baitball-ci", derandomize=True, database=None, **_COMMON)
settings.register_profile("baitball-explore", derandomize=False, **_COMMON)
