"""Wall time of one paper episode in each mode (``make bench``).

A thin script over :mod:`baitball.bench`: each case runs in a fresh process, once untimed,
then three times; the median is printed. ``baitball bench`` runs every case.
"""

from __future__ import annotations

import sys

from baitball import bench


def main() -> int:
    print(bench.header())
    rows = []
    for spec in bench.plan(quick="--quick" in sys.argv, peers=False):
        if spec["case"] == "paper":
            rows.append(bench.run_isolated(spec))
            print(bench.format_row(rows[-1]))
    return 1 if any("error" in r for r in rows) else 0


if __name__ == "__main__":
    sys.exit(main())
