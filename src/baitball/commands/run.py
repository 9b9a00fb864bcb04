"""``baitball run``: one episode, written with its figures."""

from __future__ import annotations

import time

from ..recorder import atomic_write, json_bytes, simulate, write_run
from ._common import add_config_arguments, config_from_args, output_dir, seed_type

NAME = "run"
HELP = "run one episode and write summary.json, trajectory.npz, config.yaml and frames.png"


def add_arguments(p):
    add_config_arguments(p)
    p.add_argument("--seed", type=seed_type, default=0, help="episode seed (default 0)")
    p.add_argument("--out", default="out/run", metavar="DIR",
                   help="output directory (default out/run)")


def main(args) -> int:
    cfg = config_from_args(args)
    out = output_dir(args.out)
    t0 = time.perf_counter()
    run = simulate(cfg, args.seed)[0]
    wall = time.perf_counter() - t0
    write_run(run, out)
    from ..viz.frames import plot_frames
    plot_frames(run.trajectory, out / "frames.png",
                title=f"seed {args.seed}: {cfg.sim.mode}, {cfg.controller.kind}")
    atomic_write(out / "timing.json", json_bytes({"wall_s": wall,
                                                  "steps_per_s": run.summary["steps"] / wall}))
    s = run.summary
    print(f"{s['end_reason']} at t = {s['t_end']:.1f} s: killed {s['killed']}, escaped "
          f"{s['escaped']}, alive {s['alive']}, attacks {s['attacks']} -> {out}")
    return 0
