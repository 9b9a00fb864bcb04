"""``baitball bench``: speed and scale, side by side with the peers (docs/performance.md)."""

from __future__ import annotations

from pathlib import Path

from ..errors import UsageError
from ._common import add_force_argument, output_file, small_count

NAME = "bench"
HELP = "measure steps per second: paper episode, batches, large swarms and peers"


def add_arguments(p):
    p.add_argument("--quick", action="store_true",
                   help="every case, small enough for CI (seconds, not minutes)")
    p.add_argument("--json", metavar="FILE",
                   help="also write the rows to FILE, one JSON object a line")
    add_force_argument(p)
    p.add_argument("--repeats", type=small_count, default=3, metavar="N",
                   help="timed repeats per case; the median is reported (default 3)")
    p.add_argument("--no-peers", action="store_true",
                   help="skip VMAS and MPE2 even when installed")
    p.add_argument("--strategies", action="store_true",
                   help="only the paper episode (point-mass) under each plug-in strategy, "
                   "beside the paper's")


def main(args) -> int:
    from .. import bench
    from ..storage import single_output
    if args.repeats < 1:
        raise UsageError(f"--repeats: must be >= 1, got {args.repeats}")
    out = None
    if args.json:
        out = output_file(Path(args.json), "--json", NAME, args.force)
    rows = bench.run(quick=args.quick, peers=not args.no_peers, repeats=args.repeats,
                     strategies_only=args.strategies)
    if out is not None:
        import json
        meta = dict(case="machine", **bench.machine())
        text = "".join(json.dumps(r) + "\n" for r in [meta, *rows])
        with single_output(out, NAME, args.force, "--json") as tmp:
            tmp.write_text(text)
        print(f"rows -> {out}")
    return 1 if any("error" in r for r in rows) else 0
