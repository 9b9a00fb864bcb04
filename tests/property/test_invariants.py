"""Every step of every drawn episode keeps the state's invariants (docs/reliability.md).

The invariants are listed in :func:`baitball_strategies.check_state` and
:func:`baitball_strategies.check_step`: no NaN or infinity, killed + escaped + in play
= prey count, kills and escapes are final, speeds within their limits, predator states
in 0..4 with consistent bookkeeping, the episode ends by ``t_max``.
"""

from __future__ import annotations

import json

import numpy as np
from hypothesis import example, given, strategies as st

from baitball.config import load_config
from baitball.recorder import json_bytes, simulate

from baitball_strategies import configs, profile, run, seeds


def _big(n: int, p: int, mode: str):
    """The largest teams on a short episode (explicit examples: always run)."""
    cfg = load_config(overrides=[f"prey.count={n}", f"predators.count={p}",
                                 f"sim.mode={mode}", "sim.t_max=1.0",
                                 "prey.start.cols=null", "predators.start.cols=null",
                                 "predators.start.center=[0.0, 2.0]",
                                 "predators.start.spacing=1.0"])
    return cfg


@given(cfg=configs(), seed=seeds())
@example(cfg=_big(64, 64, "point-mass"), seed=0)
@example(cfg=_big(64, 1, "unicycle"), seed=1)
@example(cfg=_big(1, 64, "unicycle"), seed=2)
@profile("invariants")
def test_every_step_keeps_the_invariants(cfg, seed):
    states = run(cfg, [seed])
    assert states[-1].done.all()


@given(cfg=configs(), seeds_=st.lists(seeds(), min_size=1, max_size=3))
@profile("summary")
def test_summary_counts_match_the_state_and_serialise(cfg, seeds_):
    runs = simulate(cfg, seeds_, record=False)
    last = run(cfg, seeds_, check=False)[-1]
    P = cfg.predators.count
    for b, r in enumerate(runs):
        s = r.summary
        alive, escaped = last.alive[b], last.escaped[b]
        assert s["killed"] == int((~alive).sum()) == len(s["kill_times"])
        assert s["escaped"] == int(escaped.sum()) == len(s["escape_times"])
        assert s["alive"] == int((alive & ~escaped).sum())
        assert s["killed"] + s["escaped"] + s["alive"] == cfg.prey.count
        assert s["steps"] == int(last.steps[b]) and s["t_end"] == float(last.t[b])
        # every predator is in exactly one state at every step
        assert np.isclose(sum(s["time_in_state"].values()), P * s["t_end"], rtol=1e-9)
        json.loads(json_bytes(s))  # strict JSON: no NaN or inf anywhere
