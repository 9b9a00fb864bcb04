"""What every measurement shares: timed repeats, the row of a case, peak memory."""

from __future__ import annotations

import statistics


def peak_rss_mb() -> float:
    import resource
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0


#: Timed repeats go on until they add up to this many seconds (at most MAX_REPEATS): one
#: paper episode takes 0.05 s, too short for a median of 3 on a shared machine.
MIN_TIMED_S = 1.0
MAX_REPEATS = 25


def repeat(fn, spec: dict) -> list:
    """Results of ``fn() -> (wall_s, ...)``, at least ``spec["repeats"]`` of them."""
    out = [fn() for _ in range(spec["repeats"])]
    least = spec.get("min_s", MIN_TIMED_S)
    while sum(r[0] for r in out) < least and len(out) < MAX_REPEATS:
        out.append(fn())
    return out


def make_row(spec: dict, n: int, p: int, B: int, steps: int, walls: list[float], **extra) -> dict:
    wall = statistics.median(walls)
    row = dict(case=spec["case"], mode=spec.get("mode"), backend=spec.get("backend"),
               n_prey=n, n_predators=p, batch=B, steps=steps,
               steps_per_s=steps / wall, agent_steps_per_s=steps * B * (n + p) / wall,
               wall_s=wall, peak_rss_mb=peak_rss_mb(), repeats=len(walls),
               wall_s_all=walls)
    row.update(extra)
    return row
