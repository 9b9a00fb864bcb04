"""``baitball run``: one episode, written with its figures."""

from __future__ import annotations

import time

from ..progress import progress_bar
from ..recorder import atomic_write, json_bytes, simulate, write_run
from ._common import add_config_arguments, config_from_args, output_dir, seed_type

NAME = "run"
HELP = ("run one episode and write summary.json, trajectory.npz, config.yaml, frames.png "
        "and figures/")


def add_arguments(p):
    add_config_arguments(p)
    p.add_argument("--seed", type=seed_type, default=0, help="episode seed (default 0)")
    p.add_argument("--out", default="out/run", metavar="DIR",
                   help="output directory (default out/run)")
    p.add_argument("--no-plots", action="store_true",
                   help="write no figure (neither frames.png nor figures/)")
    p.add_argument("--quiet", action="store_true", help="no progress bar on stderr")


def main(args) -> int:
    cfg = config_from_args(args)
    out = output_dir(args.out)
    t0 = time.perf_counter()
    with progress_bar("run", quiet=args.quiet) as bar:
        run = simulate(cfg, args.seed, progress=bar)[0]
    wall = time.perf_counter() - t0
    write_run(run, out)
    if not args.no_plots:
        from ..viz.figures import write_figures
        with progress_bar("figures", quiet=args.quiet) as bar:
            write_figures(run.trajectory, run.summary, out / "figures", progress=bar)
        # The eight frames also at the top of the run directory, where they always were.
        atomic_write(out / "frames.png", (out / "figures" / "frames.png").read_bytes())
    atomic_write(out / "timing.json", json_bytes({"wall_s": wall,
                                                  "steps_per_s": run.summary["steps"] / wall}))
    s = run.summary
    print(f"{s['end_reason']} at t = {s['t_end']:.1f} s: killed {s['killed']}, escaped "
          f"{s['escaped']}, alive {s['alive']}, attacks {s['attacks']} -> {out}")
    return 0
