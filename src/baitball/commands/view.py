"""``baitball view``: a self-contained replay page of a run."""

from __future__ import annotations

import webbrowser
from pathlib import Path

from ..errors import RunDataError, UsageError, directory_problem
from ..storage import single_output
from ._common import add_force_argument, lock_if_inside as _lock, output_file

NAME = "view"
HELP = "write RUN_DIR/replay.html, a self-contained page that replays the run in a browser"


#: Trajectory members the page shows when present
REPLAY_KEYS = ("pred_cog_est", "pred_target_est", "prey_food_est", "pred_theta",
               "pred_target", "food_pos")


def add_arguments(p):
    p.add_argument("run_dir", metavar="RUN_DIR", help="a run directory (baitball run --out)")
    p.add_argument("--out", metavar="FILE", default=None,
                   help="output file (default RUN_DIR/replay.html)")
    add_force_argument(p)
    p.add_argument("--open", action="store_true",
                   help="open the page in the default web browser")


def main(args) -> int:
    from ..viz.replay import write_replay
    from ..viz.rundata import load_run
    run_dir = Path(args.run_dir)
    if directory_problem(run_dir):
        raise UsageError(directory_problem(run_dir))
    out = output_file(Path(args.out) if args.out else run_dir / "replay.html",
                      command="view", force=args.force)
    with _lock(run_dir, out, "view"):
        try:
            run = load_run(run_dir, want=REPLAY_KEYS)
        except RunDataError as exc:
            raise UsageError(str(exc)) from None
        with single_output(out, "view", args.force) as tmp:
            info = write_replay(run, tmp)
    print(f"replay page, {info['bytes'] / 1024:.0f} KiB -> {out}")
    if args.open:
        url = out.resolve().as_uri()
        if not webbrowser.open(url):
            raise UsageError(f"no web browser found to open {url}; open the file by hand")
    return 0
