"""Large swarms (``case="scale"``): steps per second, memory, and the run's validity."""

from __future__ import annotations

import json
import statistics
import time

import numpy as np

from .cases import ScaleScenario
from .timing import make_row, peak_rss_mb


def scale_check(cfg, states) -> dict:
    """Validity figures of a scale run: summary, no NaN, counts, speeds within limits."""
    from ..metrics import Monitor, summary
    mon = Monitor(cfg, states[0])
    vmax = 0.0
    pr, pd = cfg.prey, cfg.predators
    N = states[0].n_prey
    speed_ok, finite = True, True
    for old, new in zip(states, states[1:]):
        mon.update(old, new)
        sp = np.sqrt((new.vel ** 2).sum(axis=-1))
        vmax = max(vmax, float(sp.max()))
        speed_ok &= bool((sp[:, :N] <= pr.v_max + 1e-9).all()
                         and (sp[:, N:] <= pd.v_max + 1e-9).all())
        finite &= all(np.isfinite(new.__dict__[k]).all() for k in
                      ("pos", "theta", "vel", "w", "vg", "xg", "wp", "vw"))
    s = summary(cfg, states[-1], mon, 0, 0)
    counts = s["killed"] + s["escaped"] + s["alive"] == N
    json.dumps(s, allow_nan=False)  # no NaN in the summary
    return dict(valid=bool(finite and counts and speed_ok), killed=s["killed"],
                escaped=s["escaped"], alive=s["alive"], max_speed=vmax,
                min_prey_distance=s["min_prey_distance"])


def scale(spec):
    from ..config import load_config
    from ..engine import init, step
    n, p, K = spec["n_prey"], spec["n_predators"], spec["steps"]
    cfg = load_config("paper", overrides=ScaleScenario().overrides(n, p, spec["mode"],
                                                                 spec.get("obstacles", 0)))
    small = load_config("paper", overrides=ScaleScenario().overrides(100, 4, spec["mode"]))
    eng, st = init(small, [0], backend=spec["backend"])  # load the kernels
    step(eng, step(eng, st))
    walls, t_init = [], []
    for _ in range(spec["repeats"]):
        t0 = time.perf_counter()
        eng, st = init(cfg, [0], backend=spec["backend"])
        t1 = time.perf_counter()
        states = [st]
        for _ in range(K):
            states.append(step(eng, states[-1]))
        walls.append(time.perf_counter() - t1)
        t_init.append(t1 - t0)
        if len(walls) < spec["repeats"]:
            del states
    row = make_row(spec, n, p, 1, K, walls, init_s=statistics.median(t_init),
                   ms_per_step=1e3 * statistics.median(walls) / K,
                   arena=cfg.sim.arena, note=f"first {K} steps, seed 0, school spacing 0.8")
    row["obstacles"] = spec.get("obstacles", 0)
    row["peak_rss_mb"] = peak_rss_mb()
    row.update(scale_check(cfg, states))
    return row
