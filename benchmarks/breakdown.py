"""Where a step's time goes, per backend: ``python benchmarks/breakdown.py``.

cProfile over a run of steps; a compiled kernel shows as one call, so the table splits
each step into kernel time, noise draws and the Python/numpy around them.
"""

from __future__ import annotations

import cProfile
import pstats
import sys

from baitball.bench import ScaleScenario
from baitball.config import load_config
from baitball.engine import init, step


def profile(cfg, backend, seeds, steps, top=8):
    eng, st = init(cfg, seeds, backend=backend)
    spare = st.copy()  # two states in turn, as simulate steps
    for _ in range(3):  # load the kernels
        st, spare = step(eng, st, out=spare), st
    prof = cProfile.Profile()
    prof.enable()
    for _ in range(steps):
        st, spare = step(eng, st, out=spare), st
    prof.disable()
    stats = pstats.Stats(prof)
    total = stats.total_tt
    print(f"\n{backend}, {cfg.sim.mode}, N={cfg.prey.count}, P={cfg.predators.count}, "
          f"B={len(seeds)}: {1e3 * total / steps:.3f} ms/step under the profiler")
    rows = sorted(stats.stats.items(), key=lambda kv: -kv[1][2])[:top]
    for (file, line, name), (cc, nc, tt, ct, callers) in rows:
        short = file.rsplit("/", 1)[-1]
        print(f"  {100 * tt / total:5.1f}%  {1e3 * tt / steps:8.3f} ms/step  {short}:{name}")


def main() -> int:
    quick = "--quick" in sys.argv
    for mode in ("point-mass", "unicycle"):
        cfg = load_config("paper", overrides=[f"sim.mode={mode}"])
        profile(cfg, "fast", [0], 20 if quick else 200)
        profile(cfg, "fast", [0], 50 if quick else 500)
    cfg = load_config("paper", overrides=["sim.mode=point-mass"])
    profile(cfg, "fast", list(range(64 if quick else 1024)), 3 if quick else 20)
    n, p = (1_000, 10) if quick else (10_000, 100)
    cfg = load_config("paper", overrides=ScaleScenario().overrides(n, p, "point-mass"))
    profile(cfg, "sparse", [0], 3 if quick else 10)
    return 0


if __name__ == "__main__":
    sys.exit(main())
