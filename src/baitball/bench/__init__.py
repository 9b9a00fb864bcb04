"""Benchmarks: steps per second of the paper scenario, of batches and of large swarms,
side by side with the simulators a user would pick instead (VMAS, MPE2); ``baitball
bench`` runs them (docs/performance.md). The model never imports this package.

Every case runs in a fresh Python process (``python -m baitball.bench --case JSON``), so
its ``peak_rss_mb`` is its own and no case warms the next one's caches; a case first runs
once untimed (compiled kernels load from numba's cache, or compile), then ``repeats``
timed times, and reports the median. Peers are imported only here, and only when the
optional extra ``[bench]`` is installed.

Rows (one JSON object a line) carry ``case, mode, backend, n_prey, n_predators, batch,
steps, steps_per_s, agent_steps_per_s, wall_s, peak_rss_mb``; peer rows add ``peer`` and
``ratio`` = baitball's agent-steps/s over the peer's at the same agent counts and batch,
both timed in turns in the peer's process (``ours_agent_steps_per_s``), so that a change of
load on a shared machine hits both sides of the ratio.

The modules, by concern:

- :mod:`.cases`: the cases of a run (:func:`plan`) and the layout of the scale cases;
- :mod:`.harness`: each case in a fresh process, the whole run printed;
- :mod:`.peers`: finding VMAS's and MPE2's ``simple_tag`` without importing them;
- :mod:`.timing`: timed repeats and the row of a case;
- one module a measurement: :mod:`.episode` (the paper episode, batches), :mod:`.scale`,
  :mod:`.interfaces` (the learning interfaces), :mod:`.peer_runs`, :mod:`.compiling`;
- :mod:`.report`: ratios, growth with N, the targets, the printed table, the machine.
"""

from __future__ import annotations

import os

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")  # as the command line does (cli.py)

from .cases import (BATCH_STEPS, OBSTACLES, OBSTACLES_QUICK, PAPER_N, PAPER_P,  # noqa: E402
                    ScaleScenario, plan, strategy_sets)
from .harness import run, run_case, run_isolated  # noqa: E402
from .peers import (MPE_HOMES, PeerScenarioMissing, peer_source, peers_available,  # noqa: E402
                    pick_version, simple_tag, simple_tag_source, vmas_simple_tag)
from .report import (add_growth, add_ratios, format_row, format_target, header,  # noqa: E402
                     machine, strategy_table, targets)
from .scale import scale_check  # noqa: E402

__all__ = ["ScaleScenario", "plan", "run", "run_case", "run_isolated", "add_ratios",
           "PeerScenarioMissing", "pick_version", "simple_tag", "simple_tag_source",
           "vmas_simple_tag", "peer_source", "peers_available", "MPE_HOMES",
           "strategy_sets", "strategy_table", "header", "BATCH_STEPS", "OBSTACLES",
           "OBSTACLES_QUICK", "PAPER_N", "PAPER_P",
           "add_growth", "targets", "format_row", "format_target", "machine", "scale_check"]
