"""What the Runner's non-finite guard costs on the paper episode (docs/reliability.md).

Episodes with the guard (a check every GUARD_EVERY steps) and without it
(``check_every=0``) are interleaved in one process, ``--repeats`` of each (default 40),
so both see the same machine; the minimum and median of each are printed with the
overhead, and the guard's cost when a runner is made (the start checked, the start and
the streams kept for a replay), which ``check_every=0`` still pays. Usage:
``python benchmarks/guard.py [--repeats N]``.
"""

from __future__ import annotations

import statistics
import sys
import time

from baitball.config import load_config
from baitball.engine import GUARD_EVERY, Runner, check_finite, init


def episode(cfg, every: int) -> float:
    eng, st = init(cfg, [0])
    t0 = time.perf_counter()
    run = Runner(eng, st, check_every=every)
    while not run.state.done.all():
        run.step()
    return time.perf_counter() - t0


def made(cfg, n: int = 200) -> float:
    """Seconds the guard adds to making a runner: the check and the two copies."""
    eng, st = init(cfg, [0])
    t0 = time.perf_counter()
    for _ in range(n):
        check_finite(st)
        st.copy()
        eng.streams.copy()
    return (time.perf_counter() - t0) / n


def main() -> int:
    repeats = int(sys.argv[sys.argv.index("--repeats") + 1]) if "--repeats" in sys.argv else 40
    print(f"guard every {GUARD_EVERY} steps; {repeats} episodes each way, interleaved")
    for mode in ("point-mass", "unicycle"):
        cfg = load_config("paper", overrides=[f"sim.mode={mode}"])
        episode(cfg, GUARD_EVERY), episode(cfg, 0)  # load the kernels
        on, off = [], []
        for _ in range(repeats):
            on.append(episode(cfg, GUARD_EVERY))
            off.append(episode(cfg, 0))
        lo = min(on) / min(off) - 1
        med = statistics.median(on) / statistics.median(off) - 1
        print(f"{mode:10s} guarded {min(on) * 1e3:7.2f} ms (median {statistics.median(on) * 1e3:.2f}),"
              f" unguarded {min(off) * 1e3:7.2f} ms (median {statistics.median(off) * 1e3:.2f}):"
              f" {lo * 100:+.2f}% (median {med * 100:+.2f}%); making a runner "
              f"{made(cfg) * 1e6:.0f} us")
    return 0


if __name__ == "__main__":
    sys.exit(main())
