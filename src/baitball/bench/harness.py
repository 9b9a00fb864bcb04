"""The harness: every case in a fresh Python process (``python -m baitball.bench
--case JSON``), the rows printed as they come, then the summaries."""

from __future__ import annotations

import json
import subprocess
import sys

from .peers import PeerScenarioMissing, peer_source, peers_available
from .cases import plan
from .report import (add_growth, add_ratios, format_row, format_target, header, strategy_table,
                     targets)
from .timing import MIN_TIMED_S


def run_case(spec: dict) -> dict:
    """Run one case in this process and return its row."""
    from .compiling import compile_case
    from .episode import batch, paper
    from .interfaces import env_case
    from .peer_runs import mpe2_case, vmas_case
    from .scale import scale
    fn = {"paper": paper, "batch": batch, "scale": scale, "env": env_case,
          "compile": compile_case}.get(spec["case"])
    if fn is None:
        fn = {"vmas": vmas_case, "mpe2": mpe2_case}[spec["peer"]]
    return fn(spec)


def run_isolated(spec: dict, timeout: float = 1800) -> dict:
    """Run one case in a fresh interpreter; a failure becomes a row with ``error``."""
    cmd = [sys.executable, "-m", "baitball.bench", "--case", json.dumps(spec)]
    try:
        res = subprocess.run(cmd, capture_output=True, text=True, timeout=timeout)
    except subprocess.TimeoutExpired:
        return dict(spec, error=f"timed out after {timeout:.0f} s")
    lines = [ln for ln in res.stdout.splitlines() if ln.startswith("{")]
    if res.returncode != 0 or not lines:
        err = (res.stderr.strip().splitlines() or ["no output"])[-1]
        return dict(spec, error=err)
    return json.loads(lines[-1])



def run(quick: bool = False, peers: bool = True, repeats: int = 3, echo=print,
        strategies_only: bool = False) -> list[dict]:
    """Run every case (peers when installed), print the table, return the rows."""
    have = peers_available()
    cases = plan(quick, peers, repeats, strategies_only)
    skipped = sorted({c["peer"] for c in cases if c["case"] == "peer" and not have[c["peer"]]})
    cases = [c for c in cases if c["case"] != "peer" or have[c["peer"]]]
    found = {}  # peer -> what its cases run, or why they cannot
    for peer in sorted({c["peer"] for c in cases if c["case"] == "peer"}):
        try:
            found[peer] = peer_source(peer)
        except PeerScenarioMissing as exc:
            found[peer] = exc
    echo(header())
    rows = []
    for spec in cases:
        why = found.get(spec.get("peer")) if spec["case"] == "peer" else None
        # a peer installed without its scenario: an error row, no process started
        row = dict(spec, error=str(why)) if isinstance(why, Exception) else run_isolated(spec)
        rows.append(row)
        echo(format_row(row))
    add_ratios(rows)
    add_growth(rows)
    echo("")
    for line in strategy_table(rows):
        echo(line)
    echo("")
    for r in rows:
        if r.get("case") in ("peer", "scale") and "error" not in r:
            echo(format_row(r))
    for peer, what in found.items():
        echo(f"peer {peer}: {what}")
    if skipped:
        echo(f"peers not installed: {', '.join(skipped)} (pip install 'baitball[bench]')")
    if not quick and not strategies_only:
        goals = targets(rows)
        echo("targets:")
        for t in goals:
            echo(format_target(t))
        rows.extend(goals)
    echo(f"figures: median of at least {1 if quick else repeats} timed repeats (more until "
         f"they add up to {MIN_TIMED_S:g} s) after one untimed run, each case in a fresh "
         "process; on a shared machine expect noise")
    return rows


def child() -> int:
    import argparse
    ap = argparse.ArgumentParser(prog="python -m baitball.bench")
    ap.add_argument("--case", required=True, help="JSON case spec")
    spec = json.loads(ap.parse_args().case)
    try:
        row = run_case(spec)
    except PeerScenarioMissing as exc:  # the message alone, the last line the parent reads
        print(exc, file=sys.stderr)
        return 1
    print(json.dumps(row))
    return 0
