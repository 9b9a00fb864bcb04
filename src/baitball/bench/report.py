"""The rows of a run put together: ratios to the peers, growth with N, the issue's
targets, and the printed table."""

from __future__ import annotations

import math

import numpy as np

from .cases import OBSTACLES


def add_ratios(rows: list[dict]) -> None:
    """Give each peer row without them ``ratio`` = baitball / peer agent-steps/s at the same
    batch (baitball's point-mass ``batch`` row; ``ratio_unicycle`` its unicycle row). Peer
    cases measure theirs side by side, which these rows keep."""
    ours = {(r["mode"], r["batch"]): r for r in rows
            if r.get("case") == "batch" and r.get("backend") == "fast" and "error" not in r}
    for r in rows:
        if r.get("case") != "peer" or "error" in r or "ratio" in r:
            continue
        for mode, key in (("point-mass", "ratio"), ("unicycle", "ratio_unicycle")):
            o = ours.get((mode, r["batch"]))
            r[key] = o["agent_steps_per_s"] / r["agent_steps_per_s"] if o else None


def _exponents(a: dict, b: dict) -> tuple[float, float]:
    ratio = b["n_prey"] / a["n_prey"]
    grow = math.log(b["ms_per_step"] / a["ms_per_step"]) / math.log(ratio)
    nlogn = math.log(b["n_prey"] * math.log(b["n_prey"])
                     / (a["n_prey"] * math.log(a["n_prey"]))) / math.log(ratio)
    return grow, nlogn


def add_growth(rows: list[dict]) -> None:
    """Cost per step against N on the scale rows: the exponent ``a`` of ``t ~ N^a``
    from the previous size (``growth_exponent``) and from the smallest
    (``growth_exponent_total``), beside the exponents of ``N log N`` over the same spans."""
    for mode in ("point-mass", "unicycle"):
        sc = sorted((r for r in rows if r.get("case") == "scale" and r.get("mode") == mode
                     and "error" not in r and not r.get("obstacles")),
                    key=lambda r: r["n_prey"])
        for a, b in zip(sc, sc[1:]):
            b["growth_exponent"], b["nlogn_exponent"] = _exponents(a, b)
            b["growth_exponent_total"], b["nlogn_exponent_total"] = _exponents(sc[0], b)


def _find(rows, **match):
    for r in rows:
        if "error" not in r and all(r.get(k) == v for k, v in match.items()):
            return r
    return None


def targets(rows: list[dict]) -> list[dict]:
    """The targets against the rows of a full run (the step's issue: a paper episode at
    60,000 / 25,000 steps/s, 40x VMAS at B = 1024, a first run in 10 s, a cached one in
    1 s; the earlier targets kept): one row each with ``target``,
    ``value``, ``need`` and ``met`` (None when a row it needs is missing)."""
    out = []

    def add(name, value, need, ok):
        out.append(dict(case="target", target=name, value=value, need=need,
                        met=None if value is None else bool(ok(value, need))))

    ge, le = (lambda v, n: v >= n), (lambda v, n: v <= n)
    for mode, need in (("point-mass", 60_000), ("unicycle", 25_000)):
        r = _find(rows, case="paper", mode=mode, backend="fast", strategy=None)
        add(f"paper episode, {mode}, steps/s", r and r["steps_per_s"], need, ge)
    vmas = _find(rows, case="peer", peer="VMAS simple_tag", batch=1024)
    add("B = 1024, point-mass agent-steps/s over VMAS simple_tag's", vmas and vmas["ratio"],
        40, ge)
    for api in ("parallel", "aec"):
        r = _find(rows, case="peer", peer=f"MPE2 simple_tag ({api})")
        add(f"B = 1, point-mass agent-steps/s over MPE2 simple_tag's ({api})",
            r and r["ratio"], 100, ge)
    for mode, need in (("point-mass", 25), ("unicycle", 20)):
        r = _find(rows, case="scale", mode=mode, n_prey=10_000, obstacles=0)
        add(f"10,000 prey + 100 predators, {mode}, steps/s", r and r["steps_per_s"], need, ge)
    r = _find(rows, case="scale", mode="point-mass", n_prey=10_000, obstacles=OBSTACLES)
    add(f"10,000 prey + 100 predators among {OBSTACLES} obstacles, point-mass, steps/s",
        r and r["steps_per_s"], 15, ge)
    r = _find(rows, case="scale", mode="point-mass", n_prey=100_000)
    add("100,000 prey, peak RSS MB", r and r["peak_rss_mb"], 1024, le)
    if r is not None and "growth_exponent_total" in r:
        add("cost per step from 1,000 to 100,000 prey: exponent of N (N log N's)",
            r["growth_exponent_total"], round(r["nlogn_exponent_total"], 3), le)
    r = _find(rows, case="env", api="parallel")
    add("PettingZoo parallel_env, one point-mass episode, agent-steps/s",
        r and r["agent_steps_per_s"], 30_000, ge)
    r = _find(rows, case="env", api="make_vec", batch=256)
    add("gymnasium.make_vec Hunt-v0 x256, point-mass, agent-steps/s",
        r and r["agent_steps_per_s"], 400_000, ge)
    r = _find(rows, case="compile")
    add("first run, compiling, wall s", r and r["cold_s"], 10, le)
    add("cached run of the paper scenario, wall s", r and r["cached_s"], 1.0, le)
    return out


def format_target(t: dict) -> str:
    met = {True: "met", False: "MISSED", None: "not measured"}[t["met"]]
    value = "-" if t["value"] is None else f"{t['value']:,.2f}"
    sign = "<=" if any(w in t["target"] for w in ("RSS", "exponent", "wall s")) else ">="
    return f"  {met:<12} {t['target']}: {value} (need {sign} {t['need']:,})"


_COLS = [("case", "{:<6}"), ("mode", "{:<10}"), ("backend", "{:<9}"), ("n_prey", "{:>7}"),
         ("n_predators", "{:>4}"), ("batch", "{:>5}"), ("steps", "{:>5}"),
         ("steps_per_s", "{:>10.1f}"), ("agent_steps_per_s", "{:>12.0f}"),
         ("wall_s", "{:>8.3f}"), ("peak_rss_mb", "{:>7.0f}"), ("peer", "{:<26}"),
         ("ratio", "{:>7.1f}")]
_HEAD = ["case", "mode", "backend", "N", "P", "B", "steps", "steps/s", "agent-steps/s",
         "wall s", "RSS MB", "peer", "ratio"]


def format_row(r: dict) -> str:
    if "error" in r:
        what = r.get("peer") or r.get("mode")
        return f"{r['case']:<6} {what:<10} ERROR: {r['error']}"
    out = []
    for (key, fmt), head in zip(_COLS, _HEAD):
        v = r.get(key)
        width = int("".join(c for c in fmt.split(":")[1] if c.isdigit() or c == ".")
                    .split(".")[0] or 0)
        out.append(" " * width if v is None else fmt.format(v))
    line = " ".join(out)
    if r.get("case") == "scale":
        line += f"  {r['ms_per_step']:.1f} ms/step, valid={r['valid']}"
        if r.get("obstacles"):
            line += f", among {r['obstacles']} obstacles"
        if "growth_exponent" in r:
            line += (f", N^{r['growth_exponent']:.2f} from the last size (N log N: "
                     f"^{r['nlogn_exponent']:.2f}), N^{r['growth_exponent_total']:.2f} from "
                     f"the first (^{r['nlogn_exponent_total']:.2f})")
    if r.get("ratio_unicycle") is not None:
        line += f"  (unicycle ratio {r['ratio_unicycle']:.1f})"
    if r.get("peer_source"):
        line += f"  {r['peer_source']}"
    if r.get("case") == "env":
        line += f"  {r['api']}"
    if r.get("strategy"):
        line += f"  {r['strategy']}"
    if r.get("case") == "compile":
        line = (f"compile  first run {r['cold_s']:.1f} s (compiling), then "
                f"{r['cached_s']:.2f} s (cached)")
    return line


def header() -> str:
    widths = []
    for key, fmt in _COLS:
        spec = fmt.split(":")[1].rstrip("}")
        digits = "".join(c for c in spec if c.isdigit() or c == ".").split(".")[0]
        widths.append(int(digits or 0))
    return " ".join(h.ljust(w) if "<" in f else h.rjust(w)
                    for h, w, (_, f) in zip(_HEAD, widths, _COLS))


def machine() -> dict:
    """What the figures were measured on."""
    import os
    import platform
    cpu = platform.processor()
    try:
        with open("/proc/cpuinfo") as f:
            cpu = next(ln.split(":", 1)[1].strip() for ln in f if ln.startswith("model name"))
    except (OSError, StopIteration):
        pass
    import numba

    from ..engine import entries
    return dict(cpu=cpu, cores=os.cpu_count(), kernel_threads=entries.THREADS,
                python=platform.python_version(), numpy=np.__version__,
                numba=numba.__version__)


def strategy_table(rows: list[dict]) -> list[str]:
    """The paper episode's steps/s (point-mass, fast) under each strategy, beside the
    paper's and as a share of it."""
    paper = [r for r in rows if r.get("case") == "paper" and r.get("mode") == "point-mass"
             and r.get("backend") == "fast"]
    ref = _find(paper, strategy=None)
    out = ["the paper episode under each strategy (point-mass, fast backend, seed 0):",
           f"  {'strategy':<38} {'steps':>6} {'steps/s':>10} {'of the paper':>13}"]
    for r in paper:
        name = r.get("strategy") or "paper"
        if "error" in r:
            out.append(f"  {name:<38} ERROR: {r['error']}")
            continue
        share = f"{r['steps_per_s'] / ref['steps_per_s']:.2f}x" if ref else "-"
        out.append(f"  {name:<38} {r['steps']:>6} {r['steps_per_s']:>10.1f} {share:>13}")
    return out
