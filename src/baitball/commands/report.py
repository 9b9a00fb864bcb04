"""``baitball report``: means and 95% intervals of a sweep against each swept key."""

from __future__ import annotations

from pathlib import Path

from ..errors import StoreError, UsageError
from ..storage import DirLock, staged_dir
from ._common import check_replaceable, input_dir, output_dir, small_count

NAME = "report"
HELP = ("summarise a sweep directory: mean and 95 percent interval of kill ratio, escape "
        "ratio, time to resolution and attacks per kill against each swept key")


def add_arguments(p):
    p.add_argument("dir", metavar="DIR", help="a sweep directory (baitball sweep --out)")
    p.add_argument("--out", metavar="DIR", help="where report.csv and plots go "
                   "(default DIR/report)")
    p.add_argument("--bins", type=small_count, default=5,
                   help="quantile bins of a randomly drawn key (default 5)")
    p.add_argument("--no-plots", action="store_true", help="table and CSV only")


def main(args) -> int:
    from ..sweep.report import (format_matrix, format_table, matrix, matrix_keys, plot_key,
                                plot_matrix, safe_name, summarize, to_csv)
    from ..sweep.store import MANIFEST, read_manifest, read_runs

    d = input_dir(args.dir, needs=(MANIFEST,), kind="a sweep directory")
    try:
        manifest = read_manifest(d)
        df = read_runs(d, manifest)  # every row checked against the manifest
    except StoreError as exc:
        raise UsageError(str(exc)) from None
    if df.empty:
        raise UsageError(f"{d}: no finished runs yet")
    out = output_dir(args.out or Path(d) / "report")
    table = summarize(df, manifest, bins=args.bins)
    done = f"{len(df)}/{manifest['n_runs']} runs"
    pair = matrix_keys(manifest)  # the tournament: a grid of two strategy keys
    cells = matrix(df, manifest, *pair) if pair else None
    written = ["report.csv"] + (["matrix.csv"] if pair else [])
    with DirLock(out, "report"):
        check_replaceable(out, "report")
        with staged_dir(out) as stage:  # the report whole, or the last one as it was
            (stage / "report.csv").write_bytes(to_csv(table))
            if pair:
                (stage / "matrix.csv").write_bytes(to_csv(cells))
            if not args.no_plots:
                if pair:
                    plot_matrix(cells, *pair, stage / "matrix.png",
                                title=f"{pair[0]} x {pair[1]} ({done}): mean and 95% CI")
                    written.append("matrix.png")
                for key in manifest.get("keys", []):
                    if (table["key"] == key).any():
                        name = f"{safe_name(key)}.png"
                        plot_key(table, key, stage / name,
                                 title=f"{key} ({done}): mean and 95% CI")
                        written.append(name)
    print(f"{d}: {done}, {manifest['n_points']} points x {manifest['seeds_per_point']} seeds")
    print(format_table(table))
    if pair:
        print()
        print(format_matrix(cells, *pair))
    print(f"-> {out}: {', '.join(written)}")
    return 0
