"""``baitball track``: the paper's single-UAV tracking case (Fig. 2)."""

from __future__ import annotations

import io
from pathlib import Path

import numpy as np

from ..errors import BudgetError, UsageError
from ..models.control import CONTROLLERS
from ..storage import DirLock, read_regular, staged_dir
from ..tracking_case import KEYS, simulate_tracking
from ._common import check_replaceable, output_dir, positive_float, positive_int

NAME = "track"
HELP = ("the paper's single-UAV tracking case: tracking.csv and tracking.png "
        "(--controller all: one table per law, Fig. 2 side by side)")


#: Most control steps of a track command by default (--max-steps; 30 us a step)
MAX_TRACK_STEPS = 1_000_000
#: Largest tracking table read back (one of --max-steps rows takes some 150 MB)
MAX_TABLE_BYTES = 256 << 20


def add_arguments(p):
    p.add_argument("--controller", choices=sorted(CONTROLLERS) + ["all"], default="paper",
                   help="tracking law (default: paper); 'all' runs every law and draws "
                   "Fig. 2 for each side by side")
    p.add_argument("--t-end", type=positive_float, default=30.0, help="duration [s] (default 30)")
    p.add_argument("--dt", type=positive_float, default=0.01, help="control step [s] (default 0.01)")
    p.add_argument("--out", default="out/track", metavar="DIR",
                   help="output directory (default out/track)")
    p.add_argument("--max-steps", type=positive_int, default=MAX_TRACK_STEPS, metavar="N",
                   help="refuse more than N control steps in all, t_end / dt per law "
                   f"(default {MAX_TRACK_STEPS:,}, some 30 s)")


def csv_text(data: dict) -> str:
    buf = io.StringIO()
    np.savetxt(buf, np.column_stack([data[k] for k in KEYS]), delimiter=",",
               header=",".join(KEYS), comments="", fmt="%.10g")
    return buf.getvalue()


def read_csv(path) -> dict:
    """A ``tracking*.csv`` back as the dict of :func:`baitball.tracking_case.simulate_tracking`."""
    text = read_regular(path, MAX_TABLE_BYTES, UsageError, "a tracking table")
    try:
        fh = io.StringIO(text.decode("utf-8"))
        header = fh.readline().strip().split(",")
        rows = np.loadtxt(fh, delimiter=",", ndmin=2)
    except ValueError as exc:
        raise UsageError(f"{path}: not a readable tracking table ({exc})") from None
    if tuple(header) != KEYS or rows.shape[1] != len(KEYS):
        raise UsageError(f"{path}: expected the columns {','.join(KEYS)}")
    return {k: rows[:, i] for i, k in enumerate(KEYS)}


def track_tables(d: Path) -> dict:
    """Controller name to its table in a track directory, in CONTROLLERS order."""
    found = {name: d / f"tracking-{name}.csv" for name in CONTROLLERS}
    found = {name: p for name, p in found.items() if p.is_file()}
    if not found and (d / "tracking.csv").is_file():
        found = {"tracking": d / "tracking.csv"}
    return found


def is_track_dir(d: Path) -> bool:
    return bool(track_tables(Path(d)))


def plot_track_dir(d: Path, formats=("png", "svg")) -> tuple[list[Path], dict]:
    """Fig. 2 of every table of a track directory, side by side, into ``d/figures/``.

    Returns the paths written and the drawn data per controller (see
    :func:`baitball.viz.tracking_figures.plot_tracking_comparison`).
    """
    from ..viz.tracking_figures import plot_tracking_comparison
    tables = {name: read_csv(p) for name, p in track_tables(Path(d)).items()}
    fig_dir = Path(d) / "figures"
    with staged_dir(fig_dir) as stage:  # figures/ whole, or as it was
        drawn = plot_tracking_comparison(tables, [stage / f"tracking.{fmt}" for fmt in formats],
                                         title="single-UAV tracking (paper Fig. 2)")
    return [fig_dir / f"tracking.{fmt}" for fmt in formats], drawn


def _final_error(data) -> float:
    return max(abs(data[k][-1]) for k in ("x_e", "y_e", "theta_e"))


def main(args) -> int:
    laws = len(CONTROLLERS) if args.controller == "all" else 1
    steps = args.t_end / args.dt * laws
    if steps > args.max_steps:
        raise BudgetError(f"--t-end / --dt = {steps / laws:.3g} control steps x {laws} "
                          f"law(s), more than --max-steps {args.max_steps:,}: raise --dt, "
                          "lower --t-end or raise --max-steps")
    out = output_dir(args.out)
    with DirLock(out, "track"):
        check_replaceable(out, "track")
        if args.controller == "all":
            datasets = {name: simulate_tracking(name, t_end=args.t_end, dt=args.dt)
                        for name in CONTROLLERS}
            from ..viz.tracking_figures import plot_tracking_comparison
            with staged_dir(out) as d:
                for name, data in datasets.items():
                    (d / f"tracking-{name}.csv").write_text(csv_text(data))
                plot_tracking_comparison(datasets, d / "tracking.png",
                                         title="single-UAV tracking (paper Fig. 2)")
            for name, data in datasets.items():
                print(f"{name}: final |error| {_final_error(data):.2e}")
            print(f"-> {out}")
            return 0
        data = simulate_tracking(args.controller, t_end=args.t_end, dt=args.dt)
        from ..viz.tracking_figures import plot_tracking
        with staged_dir(out) as d:
            (d / "tracking.csv").write_text(csv_text(data))
            plot_tracking(data, d / "tracking.png", title=f"controller: {args.controller}")
    err = max(abs(data[k][-1]) for k in ("x_e", "y_e", "theta_e"))
    print(f"{args.controller}: final |error| {err:.2e} -> {out}")
    return 0
