#!/usr/bin/env python
"""Soak run: 10^6 episode-steps of the paper scenario in point-mass mode.

A batch of ``--batch`` episodes runs in lockstep through the engine
(``baitball.engine.init`` / ``step``). When an episode ends, its row is respawned at
the start of the scenario with the next seed (a fresh ``init`` of one episode, whose
generator and state replace the row's), so every row is always running. An
*episode-step* is one navigation step of one running episode; the run stops when
``--steps`` of them are done.

Every step is checked with the invariants of the property suite
(``tests/property/baitball_strategies.py``: ``check_state`` on the new state and
``check_step`` between consecutive states: no NaN or inf, killed + escaped + in play
= prey count, kills and escapes final, speeds within their limits, predator states
valid, the end by ``t_max``). A failed check is counted and reported, not fatal.
Every finished episode's counts are checked against its prey count.

Memory: the resident set size (``VmRSS``) is sampled every ``--rss-every``
episode-steps; the peak is ``VmHWM``. "Flat" means the RSS after warm-up grows by
less than ``--rss-tolerance-mb`` to the end.

The result is printed as JSON and, unless ``--no-doc``, written into
``docs/reliability.md`` between the ``soak:begin`` / ``soak:end`` markers. Not part
of the test suite (about 10 minutes on one core)::

    nice python scripts/soak.py                  # the documented run
    python scripts/soak.py --steps 20000 --no-doc  # a quick look
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import sys
import time
from collections import Counter
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "tests" / "property"))

from baitball import __version__  # noqa: E402
from baitball.config import load_config  # noqa: E402
from baitball.engine import init, step  # noqa: E402
from baitball.engine.state import END_REASONS  # noqa: E402

from baitball_strategies import check_state, check_step  # noqa: E402

BEGIN, END = "<!-- soak:begin -->", "<!-- soak:end -->"


def _status_kb(field: str) -> int:
    """A ``/proc/self/status`` figure in kB (VmRSS, VmHWM)."""
    with open("/proc/self/status") as f:
        for line in f:
            if line.startswith(field + ":"):
                return int(line.split()[1])
    raise KeyError(field)


def _respawn(eng, st, rows, seeds, cfg, backend):
    """Replace episode rows ``rows`` by fresh starts seeded ``seeds``."""
    fresh_eng, fresh = init(cfg, seeds, backend=backend)
    eng.adopt(rows, fresh_eng, range(len(rows)))
    for j, b in enumerate(rows):
        for name, a in st.arrays().items():
            a[b] = getattr(fresh, name)[j]
    return st


def soak(steps: int, batch: int, seed0: int, rss_every: int, backend: str,
         overrides: list[str]) -> dict:
    cfg = load_config("paper", overrides=["sim.mode=point-mass", *overrides])
    N = cfg.prey.count
    next_seed = seed0 + batch
    eng, st = init(cfg, list(range(seed0, seed0 + batch)), backend=backend)
    check_state(cfg, st, first=True)
    done_steps = batch_steps = 0
    violations: list[str] = []
    n_violations = 0
    ends: Counter = Counter()
    episodes = kills = escapes = 0
    rss: list[tuple[int, int]] = [(0, _status_kb("VmRSS"))]
    t0 = time.perf_counter()
    next_rss = rss_every
    while done_steps < steps:
        new = step(eng, st)
        try:
            check_state(cfg, new)
            check_step(cfg, st, new)
        except AssertionError as exc:
            n_violations += 1
            if len(violations) < 10:
                violations.append(f"batch step {batch_steps}: {exc}")
        done_steps += int((~st.done).sum())
        batch_steps += 1
        st = new
        if st.done.any():
            rows = np.flatnonzero(st.done)
            for b in rows:
                killed = int((~st.alive[b]).sum())
                escaped = int(st.escaped[b].sum())
                in_play = int((st.alive[b] & ~st.escaped[b]).sum())
                if killed + escaped + in_play != N:
                    n_violations += 1
                    violations.append(f"episode count {killed}+{escaped}+{in_play} != {N}")
                ends[END_REASONS[st.end_reason[b]]] += 1
                episodes += 1
                kills += killed
                escapes += escaped
            seeds = list(range(next_seed, next_seed + len(rows)))
            next_seed += len(rows)
            st = _respawn(eng, st, rows, seeds, cfg, backend)
        if done_steps >= next_rss:
            rss.append((done_steps, _status_kb("VmRSS")))
            next_rss += rss_every
    wall = time.perf_counter() - t0
    rss.append((done_steps, _status_kb("VmRSS")))
    warm = [r for s, r in rss if s >= steps // 10] or [rss[-1][1]]
    growth_mb = (warm[-1] - warm[0]) / 1024
    return {
        "baitball": __version__, "python": platform.python_version(),
        "numpy": np.__version__, "machine": f"{platform.machine()}, {os.cpu_count()} cores",
        "scenario": "paper preset, sim.mode=point-mass" + "".join(f", {o}" for o in overrides),
        "backend": backend, "batch": batch, "seeds": f"{seed0}..{next_seed - 1}",
        "episode_steps": done_steps, "batch_steps": batch_steps,
        "simulated_s": round(done_steps * cfg.sim.dt, 3),
        "episodes_finished": episodes, "end_reasons": dict(ends),
        "kills": kills, "escapes": escapes,
        "wall_s": round(wall, 1), "episode_steps_per_s": round(done_steps / wall, 1),
        "rss_start_mb": round(rss[0][1] / 1024, 1),
        "rss_after_warmup_mb": round(warm[0] / 1024, 1),
        "rss_end_mb": round(rss[-1][1] / 1024, 1),
        "rss_min_max_after_warmup_mb": [round(min(warm) / 1024, 1), round(max(warm) / 1024, 1)],
        "rss_growth_after_warmup_mb": round(growth_mb, 2),
        "peak_rss_mb": round(_status_kb("VmHWM") / 1024, 1),
        "rss_max_sampled": [round(max(r for _, r in rss) / 1024, 1),
                            max(rss, key=lambda x: x[1])[0]],
        "rss_samples": len(rss),
        "invariant_violations": n_violations, "violation_messages": violations,
    }


def markdown(r: dict, tolerance_mb: float) -> str:
    flat = "yes" if r["rss_growth_after_warmup_mb"] < tolerance_mb else "NO"
    lines = [
        BEGIN,
        f"Last soak run: `nice python scripts/soak.py` (baitball {r['baitball']}, "
        f"Python {r['python']}, numpy {r['numpy']}, {r['machine']}, shared).",
        "",
        "| figure | value |",
        "|---|---|",
        f"| scenario | {r['scenario']}, backend `{r['backend']}` |",
        f"| what ran | {r['batch']} episodes in lockstep, each respawned at the start "
        f"(next seed) when it ended; seeds {r['seeds']} |",
        f"| episode-steps | {r['episode_steps']:,} ({r['batch_steps']:,} batch steps, "
        f"{r['simulated_s']:,} s simulated) |",
        f"| episodes finished | {r['episodes_finished']:,} "
        f"({', '.join(f'{k}: {v}' for k, v in sorted(r['end_reasons'].items()))}) |",
        f"| kills / escapes | {r['kills']:,} / {r['escapes']:,} |",
        f"| wall time | {r['wall_s']:,} s ({r['episode_steps_per_s']:,} episode-steps/s, "
        "invariants checked every step) |",
        f"| resident memory | {r['rss_start_mb']} MB at start, {r['rss_after_warmup_mb']} MB "
        f"after warm-up (10%), {r['rss_end_mb']} MB at the end; min/max after warm-up "
        f"{r['rss_min_max_after_warmup_mb'][0]}/{r['rss_min_max_after_warmup_mb'][1]} MB "
        f"over {r['rss_samples']} samples |",
        f"| memory flat | {flat} (growth after warm-up {r['rss_growth_after_warmup_mb']} MB, "
        f"tolerance {tolerance_mb} MB) |",
        f"| peak memory (VmHWM) | {r['peak_rss_mb']} MB |",
        f"| invariant violations | {r['invariant_violations']} |",
    ]
    for m in r["violation_messages"]:
        lines.append(f"\n- {m}")
    lines.append(END)
    return "\n".join(lines)


def write_doc(doc: Path, block: str) -> None:
    text = doc.read_text()
    if BEGIN not in text or END not in text:
        raise SystemExit(f"{doc}: no {BEGIN} ... {END} section to fill")
    head, rest = text.split(BEGIN, 1)
    _, tail = rest.split(END, 1)
    tmp = doc.with_name(f".{doc.name}.tmp")
    tmp.write_text(head + block + tail)
    os.replace(tmp, doc)


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--steps", type=int, default=1_000_000, help="episode-steps (default 10^6)")
    p.add_argument("--batch", type=int, default=16, help="episodes in lockstep (default 16)")
    p.add_argument("--seed0", type=int, default=0, help="first seed (default 0)")
    p.add_argument("--rss-every", type=int, default=10_000, help="RSS sample period")
    p.add_argument("--rss-tolerance-mb", type=float, default=5.0,
                   help="largest RSS growth after warm-up still called flat")
    p.add_argument("--backend", default="fast", help="engine backend (default fast)")
    p.add_argument("--set", action="append", default=[], dest="overrides",
                   help="extra config override, e.g. sim.dt=0.2")
    p.add_argument("--doc", type=Path, default=ROOT / "docs" / "reliability.md")
    p.add_argument("--no-doc", action="store_true", help="print only")
    args = p.parse_args(argv)
    r = soak(args.steps, args.batch, args.seed0, args.rss_every, args.backend, args.overrides)
    print(json.dumps(r, indent=2))
    block = markdown(r, args.rss_tolerance_mb)
    if not args.no_doc:
        write_doc(args.doc, block)
        print(f"-> {args.doc}")
    flat = r["rss_growth_after_warmup_mb"] < args.rss_tolerance_mb
    return 0 if r["invariant_violations"] == 0 and flat else 1


if __name__ == "__main__":
    sys.exit(main())
