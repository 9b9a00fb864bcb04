"""Animate a run: GIF through Pillow, MP4 through the ffmpeg shipped by imageio-ffmpeg.

A clip of ``duration = (end - start) / speed`` seconds at ``fps`` frames per second has
``n = round(duration * fps)`` frames, at simulated times spread evenly from ``start``
to ``end`` (both shown). Between two recorded steps positions are interpolated
linearly; states, kills and escapes are those of the last recorded step at or before
the frame's time (the same rule as the replay page).

Each frame shows the arena, its obstacles (filled), the food where it is at that time
(interpolated like the positions when it moves), trails, prey (hollow once escaped, a
cross where killed), predators coloured by state, their centre-of-gravity estimates
``x^g_l`` and the encircle orbit of radius ``r2`` about their mean, with the time and
the counts.
Frames are drawn with matplotlib's Agg canvas (no display needed).
"""

from __future__ import annotations

import os
import tempfile
from pathlib import Path
from typing import Callable, Iterator

import numpy as np
from matplotlib.collections import LineCollection
from matplotlib.figure import Figure
from matplotlib.lines import Line2D
from matplotlib.patches import Circle, Rectangle
from matplotlib.backends.backend_agg import FigureCanvasAgg

from ..models.events import in_play
from ..errors import BudgetError
from ..recorder import _file_mode
from .arena import food_positions, obstacle_handle, obstacle_patches
from .style import (COG_EST_COLOR, ESCAPE_COLOR, FOOD_COLOR, KILL_COLOR, ORBIT_COLOR,
                    PREY_COLOR, STATE_COLORS, STATE_LABELS, literal)

__all__ = ["frame_times", "sample", "Renderer", "animate", "FORMATS"]

FORMATS = ("gif", "mp4")
#: GIF frame delays are whole centiseconds and browsers slow down delays below 20 ms.
MAX_FPS = {"gif": 50, "mp4": 60}


def frame_times(start: float, end: float, fps: float, speed: float) -> np.ndarray:
    """Simulated times of the frames of a clip from ``start`` to ``end``.

    ``n = round((end - start) / speed * fps)`` (at least 1) times, evenly spread with
    both ends included, so the clip lasts ``n / fps`` seconds, ``duration * fps`` frames.
    """
    n = max(1, int(round((end - start) / speed * fps)))
    if n == 1:
        return np.array([float(start)])
    return start + (end - start) * np.arange(n) / (n - 1)


def sample(traj: dict, tau: float) -> dict:
    """The run at time ``tau``: positions interpolated, discrete data of the step before.

    Returns
    -------
    dict
        ``frame`` (index of the last recorded step at or before ``tau``), ``prey_pos``
        (N, 2), ``pred_pos`` (P, 2), ``cog_est`` (P, 2), ``food`` (2,) (``food_pos``
        interpolated, or the constant ``food``), ``state`` (P,), ``alive``,
        ``escaped`` (N,).
    """
    t = traj["t"]
    T = len(t)
    j = int(np.clip(np.searchsorted(t, tau + 1e-9, side="right") - 1, 0, T - 1))
    if j < T - 1:
        f = float(np.clip((tau - t[j]) / (t[j + 1] - t[j]), 0.0, 1.0))
    else:
        f = 0.0
    k = min(j + 1, T - 1)

    def lerp(a):
        return a[j] + f * (a[k] - a[j])

    return {"frame": j, "t": float(tau), "prey_pos": lerp(traj["prey_pos"]),
            "pred_pos": lerp(traj["pred_pos"]), "cog_est": lerp(traj["pred_cog_est"]),
            "food": lerp(food_positions(traj)),
            "state": traj["pred_state"][j], "alive": traj["prey_alive"][j],
            "escaped": traj["prey_escaped"][j]}


class Renderer:
    """Draws frames of a run into RGB arrays, reusing one figure and its artists.

    Parameters
    ----------
    traj : dict
        Trajectory arrays (keys of :mod:`baitball.recorder`).
    r2 : float
        Encircle radius of the orbit drawn about the mean ``x^g_l``.
    size : int
        Width and height in pixels (rounded up to a multiple of 16 for video codecs).
    trail : float
        Length of the trails in simulated seconds.
    title : str, optional
        Line above the clock.
    obstacles : sequence of CircleObstacle or PolygonObstacle
        The world's obstacles (:func:`baitball.world.obstacles`).
    """

    def __init__(self, traj: dict, r2: float, size: int = 640, trail: float = 4.0,
                 title: str | None = None, obstacles=()):
        self.traj = traj
        self.r2 = float(r2)
        self.trail = float(trail)
        self.title = title
        size = int(-(-int(size) // 16) * 16)
        dpi = 100
        self.fig = Figure(figsize=(size / dpi, size / dpi), dpi=dpi)
        self.canvas = FigureCanvasAgg(self.fig)
        ax = self.fig.add_axes((0.0, 0.1, 1.0, 0.79))
        k = size / 640                          # text scales with the frame
        self.ax = ax
        arena = float(np.ravel(traj["arena"])[0])
        pad = 1.2
        ax.set_xlim(-arena - pad, arena + pad)
        ax.set_ylim(-arena - pad, arena + pad)
        ax.set_aspect("equal")
        ax.set_axis_off()
        ax.add_patch(Rectangle((-arena, -arena), 2 * arena, 2 * arena, fill=False, lw=0.8,
                               ls="--", ec="0.55"))
        for patch in obstacle_patches(obstacles):
            ax.add_patch(patch)
        food = food_positions(traj)[0]
        self.food = ax.plot(food[0], food[1], marker="*", ms=14, color=FOOD_COLOR,
                            ls="none", zorder=2)[0]
        self.prey_trails = LineCollection([], colors=PREY_COLOR, linewidths=0.7, alpha=0.5,
                                          zorder=1)
        self.pred_trails = LineCollection([], linewidths=1.0, alpha=0.6, zorder=1)
        ax.add_collection(self.prey_trails)
        ax.add_collection(self.pred_trails)
        self.orbit = Circle((0, 0), self.r2, fill=False, ls=":", lw=1.2, ec=ORBIT_COLOR,
                            zorder=2)
        ax.add_patch(self.orbit)
        none = np.empty((0, 2))
        self.prey = ax.scatter(*none.T, s=16, c=PREY_COLOR, zorder=4)
        self.escaped = ax.scatter(*none.T, s=18, facecolors="none", edgecolors=ESCAPE_COLOR,
                                  linewidths=1.0, zorder=4)
        self.killed = ax.scatter(*none.T, s=30, marker="x", c=KILL_COLOR, linewidths=1.4,
                                 zorder=3)
        self.cog = ax.scatter(*none.T, s=36, marker="+", c=COG_EST_COLOR, linewidths=1.0,
                              zorder=5)
        self.pred = ax.scatter(*none.T, s=60, marker="^", zorder=6)
        self.clock = self.fig.text(0.02, 0.968, "", fontsize=11 * k, va="center",
                                   family="monospace")
        if title:
            self.fig.text(0.02, 0.932, literal(title), fontsize=9 * k, va="center", color="0.35")
        handles = [Line2D([], [], ls="none", marker="^", color=c, label=lab)
                   for c, lab in zip(STATE_COLORS, STATE_LABELS)]
        handles += [Line2D([], [], ls="none", marker="o", color=PREY_COLOR, label="prey"),
                    Line2D([], [], ls="none", marker="o", mfc="none", color=ESCAPE_COLOR,
                           label="escaped"),
                    Line2D([], [], ls="none", marker="x", color=KILL_COLOR, label="killed"),
                    Line2D([], [], ls="none", marker="+", color=COG_EST_COLOR,
                           label=r"$x^g_l$ estimate"),
                    Line2D([], [], ls=":", color=ORBIT_COLOR, label="orbit $r_2$"),
                    Line2D([], [], ls="none", marker="*", color=FOOD_COLOR, label="food")]
        if len(obstacles):
            handles.append(obstacle_handle())
        self.fig.legend(handles=handles, loc="lower center", ncol=6, fontsize=max(5.0, 7 * k),
                        frameon=False, bbox_to_anchor=(0.5, 0.0), handletextpad=0.3,
                        columnspacing=0.9)
        # Time bar under the clock: how far through the run this frame is.
        self.t_end = float(traj["t"][-1]) or 1.0
        self.bar = Rectangle((0.0, 0.908), 0.0, 0.006, transform=self.fig.transFigure,
                             color="0.6")
        self.fig.add_artist(self.bar)
        self.size = size

    def _trails(self, key, j, now, members):
        t = self.traj["t"]
        j0 = int(np.searchsorted(t, t[j] - self.trail, side="left"))
        past = self.traj[key][j0:j + 1]                 # (k, n, 2)
        paths = np.concatenate([past, now[None]], axis=0)
        return [paths[:, a] for a in np.flatnonzero(members)]

    def draw(self, tau: float) -> dict:
        """Update the artists for time ``tau``; returns what was drawn (see :func:`sample`)."""
        s = sample(self.traj, tau)
        j, alive, esc, state = s["frame"], s["alive"], s["escaped"], s["state"]
        active = in_play(alive, esc)
        self.prey_trails.set_segments(self._trails("prey_pos", j, s["prey_pos"], alive))
        self.pred_trails.set_segments(self._trails("pred_pos", j, s["pred_pos"],
                                                   np.ones(len(state), dtype=bool)))
        colors = np.array(STATE_COLORS)[state]
        self.pred_trails.set_color(colors)
        self.prey.set_offsets(s["prey_pos"][active])
        self.escaped.set_offsets(s["prey_pos"][alive & esc])
        self.killed.set_offsets(s["prey_pos"][~alive])
        self.pred.set_offsets(s["pred_pos"])
        self.pred.set_facecolor(colors)
        self.food.set_data([s["food"][0]], [s["food"][1]])
        hunting = state != 4  # RETURN: no prey seen, no estimate to show
        self.cog.set_offsets(s["cog_est"][hunting])
        if hunting.any() and active.any():
            self.orbit.set_center(s["cog_est"][hunting].mean(axis=0))
            self.orbit.set_visible(True)
        else:
            self.orbit.set_visible(False)
        self.clock.set_text(f"t = {tau:6.2f} s   alive {int(active.sum()):2d}   killed "
                            f"{int((~alive).sum()):2d}   escaped {int((alive & esc).sum()):2d}")
        self.bar.set_width(min(max(tau / self.t_end, 0.0), 1.0))
        return s

    def render(self, tau: float) -> np.ndarray:
        """The (H, W, 3) uint8 image of time ``tau``."""
        self.draw(tau)
        self.canvas.draw()
        return np.asarray(self.canvas.buffer_rgba())[..., :3].copy()


def _temp_path(path: Path) -> Path:
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.stem}.", suffix=path.suffix)
    os.close(fd)
    return Path(tmp)


#: Most bytes of palette frames a GIF holds before it is written (Pillow writes a GIF
#: of all its frames at once; an MP4 is streamed): 1,300 frames of 640x640
MAX_GIF_BYTES = 512 << 20


def _write_gif(frames: Iterator[np.ndarray], path: Path, fps: float) -> int:
    from PIL import Image

    first = None
    images = []
    prev = None
    for rgb in frames:
        im = Image.fromarray(rgb, "RGB")
        if first is None:
            # One palette for the clip, from the first frame: its legend already holds
            # every colour the clip uses.
            first = im.quantize(colors=256, method=Image.Quantize.MEDIANCUT,
                                dither=Image.Dither.NONE)
            im = first
        else:
            im = im.quantize(palette=first, dither=Image.Dither.NONE)
        a = np.asarray(im)
        if prev is not None and np.array_equal(a, prev):
            # Pillow merges identical consecutive frames; change one corner pixel so the
            # clip keeps exactly one frame per time step.
            a = a.copy()
            a[-1, -1] = (int(a[-1, -1]) + 1) % 256
            im = Image.fromarray(a, "P")
            im.putpalette(first.getpalette())
        prev = a
        images.append(im)
    tmp = _temp_path(path)
    try:
        images[0].save(tmp, format="GIF", save_all=True, append_images=images[1:],
                       duration=1000.0 / fps, loop=0, optimize=False, disposal=1)
        os.chmod(tmp, _file_mode())
        os.replace(tmp, path)
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise
    return len(images)


def _write_mp4(frames: Iterator[np.ndarray], path: Path, fps: float, size: int) -> int:
    import imageio_ffmpeg

    tmp = _temp_path(path)
    n = 0
    try:
        writer = imageio_ffmpeg.write_frames(
            str(tmp), (size, size), fps=fps, codec="libx264", pix_fmt_in="rgb24",
            pix_fmt_out="yuv420p", quality=7, macro_block_size=16,
            ffmpeg_log_level="error", output_params=["-movflags", "+faststart"])
        writer.send(None)
        try:
            for rgb in frames:
                writer.send(np.ascontiguousarray(rgb))
                n += 1
        finally:
            writer.close()
        os.chmod(tmp, _file_mode())
        os.replace(tmp, path)
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise
    return n


def animate(traj: dict, path, fmt: str = "gif", fps: float = 10, speed: float = 4.0,
            start: float = 0.0, end: float | None = None, size: int = 640,
            trail: float = 4.0, r2: float = 2.5, title: str | None = None,
            progress: Callable[[float], None] | None = None, obstacles=()) -> dict:
    """Write an animation of a run.

    Parameters
    ----------
    traj : dict
        Trajectory arrays.
    path : path
        Output file (written through a temporary file and a rename).
    fmt : {"gif", "mp4"}
        GIF through Pillow, MP4 (H.264) through imageio-ffmpeg's bundled ffmpeg.
    fps : float
        Frames per second of the clip.
    speed : float
        Simulated seconds per second of clip.
    start, end : float
        Simulated time window (default the whole run).
    size : int
        Frame width and height in pixels (a multiple of 16).
    trail : float
        Trail length in simulated seconds.
    r2 : float
        Encircle radius (``predators.r2``).
    title : str, optional
        Line written in the corner of each frame.
    progress : callable, optional
        Called with the fraction of frames rendered.
    obstacles : sequence of CircleObstacle or PolygonObstacle
        The world's obstacles (:func:`baitball.world.obstacles`), drawn in every frame.

    Returns
    -------
    dict
        ``frames`` (count), ``times`` (simulated time of each), ``fps``, ``duration``
        (``frames / fps``), ``size``, ``path``.
    """
    if fmt not in FORMATS:
        raise ValueError(f"format must be one of {', '.join(FORMATS)}, got {fmt!r}")
    t = traj["t"]
    end = float(t[-1]) if end is None else min(float(end), float(t[-1]))
    start = max(float(start), float(t[0]))
    if not end > start and len(t) > 1:
        raise ValueError(f"empty time window [{start}, {end}]")
    times = frame_times(start, end, fps, speed)
    held = len(times) * size * size
    if fmt == "gif" and held > MAX_GIF_BYTES:
        raise BudgetError(f"a GIF of {len(times):,} frames of {size}x{size} holds "
                          f"{held / 2**20:,.0f} MB of frames until it is written, more than "
                          f"{MAX_GIF_BYTES >> 20:,} MB: lower --size, raise --speed, or write "
                          "--format mp4 (streamed)")
    renderer = Renderer(traj, r2=r2, size=size, trail=trail, title=title,
                        obstacles=obstacles)

    def frames():
        for n, tau in enumerate(times, start=1):
            yield renderer.render(float(tau))
            if progress is not None:
                progress(n / len(times))

    path = Path(path)
    if fmt == "gif":
        count = _write_gif(frames(), path, fps)
    else:
        count = _write_mp4(frames(), path, fps, renderer.size)
    return {"frames": count, "times": times, "fps": fps, "duration": count / fps,
            "size": renderer.size, "path": path}
