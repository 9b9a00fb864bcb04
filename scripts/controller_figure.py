"""Figure for docs/model.md: the three tracking laws flying the paper scenario (seed 0).

Panels: speed achieved over speed commanded (prey, mean per step), the closest distance
between two living prey, and prey alive-and-in-play against time. Usage:
``python scripts/controller_figure.py [OUT.png]``.
"""

from __future__ import annotations

import sys

import numpy as np
from matplotlib.figure import Figure

from baitball.config import load_config
from baitball.geometry import differences, norm
from baitball.recorder import simulate
from baitball.viz.style import save_figure

KINDS = ("jiang-nijmeijer", "kanayama", "paper")


def series(traj):
    cmd = norm(traj["prey_vel_cmd"][1:])
    got = norm(traj["prey_vel"][1:])
    live = (traj["prey_alive"][1:] & ~traj["prey_escaped"][1:]) & (cmd > 0.05)
    ratio = np.where(live, got / np.where(cmd > 0, cmd, 1), np.nan)
    # mean over prey in play, then over a 2 s window: the per-step value is noisy
    k = np.ones(20)
    num = np.convolve(np.nansum(ratio, axis=1), k, "same")
    den = np.convolve(np.isfinite(ratio).sum(axis=1), k, "same")
    r = np.where(den > 0, num / np.maximum(den, 1), np.nan)
    _, d = differences(traj["prey_pos"], traj["prey_pos"])
    a = traj["prey_alive"]
    n = d.shape[1]
    pair = a[:, :, None] & a[:, None, :] & ~np.eye(n, dtype=bool)
    dmin = np.where(pair, d, np.inf).min(axis=(1, 2))
    in_play = (traj["prey_alive"] & ~traj["prey_escaped"]).sum(axis=1)
    return traj["t"][1:], r, traj["t"], dmin, in_play


def main(out="docs/img/controllers.png", seed=0):
    fig = Figure(figsize=(12, 3.6), constrained_layout=True)
    axes = fig.subplots(1, 3)
    for kind in KINDS:
        cfg = load_config("paper", overrides=[f"controller.kind={kind}"])
        run = simulate(cfg, seed)[0]
        t1, ratio, t, dmin, play = series(run.trajectory)
        axes[0].plot(t1, ratio, lw=0.8, label=kind)
        axes[1].plot(t, dmin, lw=0.8, label=kind)
        axes[2].plot(t, play, lw=1.0, label=f"{kind} (ends {run.summary['t_end']:.0f} s)")
    axes[0].set(title="prey speed achieved / commanded (2 s mean)", xlabel="t [s]", ylim=(0, 1.1))
    axes[1].set(title="closest two living prey [m]", xlabel="t [s]", ylim=(0, 1.2))
    axes[1].axhline(0.1, color="k", lw=0.6, ls="--")
    axes[2].set(title="prey in play", xlabel="t [s]")
    for ax in axes:
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7)
    fig.suptitle(f"paper scenario, seed {seed}, unicycle mode: the three tracking laws")
    save_figure(fig, out)


if __name__ == "__main__":
    main(*sys.argv[1:2])
