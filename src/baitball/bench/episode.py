"""The paper episode and batches of paper episodes (``case`` ``paper`` and ``batch``)."""

from __future__ import annotations

import time

from .cases import PAPER_N, PAPER_P
from .timing import make_row, repeat


def paper(spec):
    from ..config import load_config
    from ..engine import Runner, init
    strategy = [spec["strategy"]] if spec.get("strategy") else []
    cfg = load_config("paper", overrides=[f"sim.mode={spec['mode']}", *strategy])
    cap = spec.get("max_steps") or 10 ** 9

    def episode():
        t0 = time.perf_counter()
        run, n = Runner(*init(cfg, [0], backend=spec["backend"])), 0
        while not run.state.done.all() and n < cap:
            run.step()
            n += 1
        return time.perf_counter() - t0, n

    t0 = time.perf_counter()
    episode()  # load (or compile) the kernels
    warm = time.perf_counter() - t0
    runs = repeat(episode, spec)
    extra = {"strategy": spec["strategy"]} if strategy else {}
    return make_row(spec, PAPER_N, PAPER_P, 1, runs[0][1], [w for w, _ in runs], warmup_s=warm,
                    note="init + whole episode, seed 0" if cap > 10 ** 8 else "first steps",
                    **extra)


def batch_runner(mode: str, backend: str, B: int, K: int):
    """``run() -> (wall_s,)``: the first K steps of paper episodes 0..B-1 (kernels loaded)."""
    from ..config import load_config
    from ..engine import Runner, init
    cfg = load_config("paper", overrides=[f"sim.mode={mode}"])
    seeds = list(range(B))
    for batch in {1, B}:  # load the kernels, the threaded path too
        warm = Runner(*init(cfg, seeds[:batch], backend=backend))
        warm.step()
        warm.step()

    def run():
        runner = Runner(*init(cfg, seeds, backend=backend))
        t0 = time.perf_counter()
        for _ in range(K):
            runner.step()
        return (time.perf_counter() - t0,)
    return run


def batch(spec):
    B, K = spec["batch"], spec["steps"]
    run = batch_runner(spec["mode"], spec["backend"], B, K)
    walls = [w for w, in repeat(run, spec)]
    return make_row(spec, PAPER_N, PAPER_P, B, K, walls,
                    note=f"first {K} steps of seeds 0..{B - 1}")
