"""``baitball track``: the paper's single-UAV tracking case (Fig. 2)."""

from __future__ import annotations

import io

import numpy as np

from ..models.control import CONTROLLERS
from ..recorder import atomic_write
from ..tracking import KEYS, simulate_tracking
from ._common import output_dir

NAME = "track"
HELP = "the paper's single-UAV tracking case: tracking.csv and tracking.png"


def _positive(text: str) -> float:
    import argparse
    try:
        v = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"must be a number, got {text!r}") from None
    if not np.isfinite(v) or v <= 0:
        raise argparse.ArgumentTypeError(f"must be a positive finite number, got {text}")
    return v


def add_arguments(p):
    p.add_argument("--controller", choices=sorted(CONTROLLERS), default="paper",
                   help="tracking law (default: paper)")
    p.add_argument("--t-end", type=_positive, default=30.0, help="duration [s] (default 30)")
    p.add_argument("--dt", type=_positive, default=0.01, help="control step [s] (default 0.01)")
    p.add_argument("--out", default="out/track", metavar="DIR",
                   help="output directory (default out/track)")


def csv_text(data: dict) -> str:
    buf = io.StringIO()
    np.savetxt(buf, np.column_stack([data[k] for k in KEYS]), delimiter=",",
               header=",".join(KEYS), comments="", fmt="%.10g")
    return buf.getvalue()


def main(args) -> int:
    out = output_dir(args.out)
    data = simulate_tracking(args.controller, t_end=args.t_end, dt=args.dt)
    out.mkdir(parents=True, exist_ok=True)
    atomic_write(out / "tracking.csv", csv_text(data).encode())
    from ..viz.tracking import plot_tracking
    plot_tracking(data, out / "tracking.png", title=f"controller: {args.controller}")
    err = max(abs(data[k][-1]) for k in ("x_e", "y_e", "theta_e"))
    print(f"{args.controller}: final |error| {err:.2e} -> {out}")
    return 0
