"""Read a run directory written by ``baitball run`` for plotting, animating or replay."""

from __future__ import annotations

import json
import zipfile
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..config import Config, load_config
from ..errors import ConfigError, RunDataError

#: Trajectory keys every renderer needs (see :mod:`baitball.recorder`).
REQUIRED = ("t", "prey_pos", "prey_alive", "prey_escaped", "pred_pos", "pred_state",
            "food", "arena", "kill_time", "escape_time")


@dataclass
class RunData:
    """A recorded run: its trajectory arrays, ``summary.json`` and configuration."""

    path: Path
    trajectory: dict
    summary: dict
    config: Config


def load_trajectory(path) -> dict:
    """The arrays of a ``trajectory.npz``, checked for the keys the renderers use."""
    path = Path(path)
    if not zipfile.is_zipfile(path):
        raise RunDataError(f"{path}: not an .npz archive")
    try:
        with np.load(path, allow_pickle=False) as z:
            traj = {k: z[k] for k in z.files}
    except (OSError, ValueError, zipfile.BadZipFile, EOFError) as exc:
        raise RunDataError(f"{path}: not a readable trajectory ({exc})") from None
    odd = [k for k, v in traj.items() if not isinstance(v, np.ndarray)]
    if odd:
        raise RunDataError(f"{path}: not a readable trajectory ({odd[0]} is not an array)")
    missing = [k for k in REQUIRED if k not in traj]
    if missing:
        raise RunDataError(f"{path}: missing keys {', '.join(missing)}")
    # A 0-d array may come back 1-d from some writers (np.ascontiguousarray): read a value.
    traj["arena"] = np.asarray(traj["arena"], dtype=float).reshape(-1)[0]
    T = len(traj["t"])
    if T < 1 or traj["prey_pos"].shape[0] != T or traj["pred_pos"].shape[0] != T:
        raise RunDataError(f"{path}: arrays of inconsistent length")
    return traj


def load_run(run_dir) -> RunData:
    """Read ``trajectory.npz``, ``summary.json`` and ``config.yaml`` of a run directory.

    Raises
    ------
    RunDataError
        A file is missing, unreadable or invalid (one line naming it).
    """
    d = Path(run_dir)
    if not d.is_dir():
        raise RunDataError(f"{d}: not a run directory")
    for name in ("trajectory.npz", "summary.json", "config.yaml"):
        if not (d / name).is_file():
            raise RunDataError(f"{d}: has no {name} (write one with `baitball run --out {d}`)")
    traj = load_trajectory(d / "trajectory.npz")
    try:
        summary = json.loads((d / "summary.json").read_text())
    except (OSError, ValueError) as exc:
        raise RunDataError(f"{d / 'summary.json'}: not readable JSON ({exc})") from None
    if not isinstance(summary, dict):
        raise RunDataError(f"{d / 'summary.json'}: not a JSON object")
    try:
        cfg = load_config("paper", d / "config.yaml")
    except ConfigError as exc:
        raise RunDataError(f"{d / 'config.yaml'}: {exc}") from None
    return RunData(d, traj, summary, cfg)
