"""``baitball animate``: a GIF or MP4 of a run."""

from __future__ import annotations

import importlib.util
from pathlib import Path

from ..errors import RunDataError, UsageError, directory_problem
from ..progress import progress_bar
from ..storage import single_output
from ._common import (add_force_argument, lock_if_inside as _lock, number, output_file,
                      positive_float, positive_int)

NAME = "animate"
HELP = "write an animation of a run directory (GIF through Pillow, MP4 through imageio-ffmpeg)"


#: Most frames of a clip by default (--max-frames)
MAX_FRAMES = 6000


def add_arguments(p):
    p.add_argument("run_dir", metavar="RUN_DIR", help="a run directory (baitball run --out)")
    p.add_argument("--format", choices=("gif", "mp4"), default=None,
                   help="gif or mp4 (default: from --out's suffix, else gif)")
    p.add_argument("--fps", type=positive_int, default=10,
                   help="frames per second of the clip (default 10; GIF at most 50)")
    p.add_argument("--speed", type=positive_float, default=4.0,
                   help="simulated seconds per second of clip (default 4)")
    p.add_argument("--start", type=number(float, 0.0, strict=False), default=0.0, help="first simulated time [s]")
    p.add_argument("--end", type=positive_float, default=None,
                   help="last simulated time [s] (default: the end of the run)")
    p.add_argument("--size", type=positive_int, default=640,
                   help="width and height in pixels, rounded up to a multiple of 16 "
                   "(default 640)")
    p.add_argument("--trail", type=number(float, 0.0, strict=False), default=4.0, help="trail length [s] (default 4)")
    p.add_argument("--out", metavar="FILE", default=None,
                   help="output file (default RUN_DIR/hunt.gif or RUN_DIR/hunt.mp4)")
    add_force_argument(p)
    p.add_argument("--max-frames", type=positive_int, default=MAX_FRAMES, metavar="N",
                   help=f"refuse a clip of more than N frames (default {MAX_FRAMES:,}: "
                   "ten minutes at 10 fps)")
    p.add_argument("--quiet", action="store_true", help="no progress bar on stderr")


def main(args) -> int:
    from ..viz.animation import MAX_FPS, animate
    from ..viz.rundata import REQUIRED, load_run
    from ..world import obstacles
    run_dir = Path(args.run_dir)
    if directory_problem(run_dir):
        raise UsageError(directory_problem(run_dir))
    fmt = args.format
    if fmt is None:
        suffix = Path(args.out).suffix.lower().lstrip(".") if args.out else ""
        fmt = suffix if suffix in ("gif", "mp4") else "gif"
    out = Path(args.out) if args.out else run_dir / f"hunt.{fmt}"
    if out.suffix.lower() != f".{fmt}":
        raise UsageError(f"--out {out}: the suffix does not match --format {fmt}")
    if fmt == "mp4" and importlib.util.find_spec("imageio_ffmpeg") is None:
        raise UsageError("--format mp4 needs the viz extra (imageio-ffmpeg not installed): "
                         "pip install 'baitball[viz]'")
    if args.fps > MAX_FPS[fmt]:
        raise UsageError(f"--fps {args.fps}: at most {MAX_FPS[fmt]} for {fmt}")
    if args.size < 64 or args.size > 4096:
        raise UsageError(f"--size {args.size}: must be between 64 and 4096 pixels")
    out = output_file(out, command="animate", force=args.force)
    if args.end is not None and args.end <= args.start:
        raise UsageError(f"--end {args.end}: must be after --start {args.start}")
    with _lock(run_dir, out, "animate"):
        try:
            run = load_run(run_dir, need=REQUIRED + ("pred_cog_est",), want=("food_pos",))
        except RunDataError as exc:
            raise UsageError(str(exc)) from None
        t_end = float(run.trajectory["t"][-1])
        if args.start >= t_end:
            raise UsageError(f"--start {args.start}: the run ends at t = {t_end:.1f} s")
        end = t_end if args.end is None else min(args.end, t_end)
        frames = (end - max(args.start, float(run.trajectory["t"][0]))) / args.speed * args.fps
        if frames > args.max_frames:
            raise UsageError(f"--speed {args.speed:g}: {frames:,.0f} frames at {args.fps} fps, "
                             f"more than --max-frames {args.max_frames:,}; raise --speed, "
                             "lower --fps or shorten --start/--end")
        s = run.summary
        title = f"seed {s.get('seed', '?')}: {s.get('mode', '?')}, {s.get('controller', '?')}"
        with progress_bar(f"animate {fmt}", quiet=args.quiet) as bar, \
                single_output(out, "animate", args.force) as tmp:
            info = animate(run.trajectory, tmp, fmt, fps=args.fps, speed=args.speed,
                           start=args.start, end=args.end, size=args.size, trail=args.trail,
                           r2=run.config.predators.r2, title=title, progress=bar,
                           obstacles=obstacles(run.config))
    size_kb = out.stat().st_size / 1024
    print(f"{info['frames']} frames, {info['duration']:.1f} s at {args.fps} fps, "
          f"{info['size']}x{info['size']}, {size_kb:.0f} KiB -> {out}")
    return 0
