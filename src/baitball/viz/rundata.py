"""Read a run directory written by ``baitball run`` for plotting, animating or replay.

Every file is checked against the run schema (:mod:`baitball.schema`) as it is read,
and only the trajectory members a command needs are read; a problem is a
:class:`~baitball.errors.RunDataError` naming the file and the member. The three files
must be of one run: the configuration's team sizes and arena are the trajectory's, and
where the directory carries baitball's marker (:data:`baitball.storage.MARKER`, written
with the run) each file is the one the marker lists, with the run's id.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path
from typing import Iterable

from ..config import Config, load_config
from ..errors import ConfigError, RunDataError, UsageError, directory_problem
from ..storage import read_regular
from ..schema import BASE_KEYS, TRAJECTORY, check_summary, read_trajectory

#: Trajectory keys every renderer needs (see :mod:`baitball.recorder`).
REQUIRED = BASE_KEYS
#: Largest summary.json read [bytes]
MAX_SUMMARY_BYTES = 64 << 20


@dataclass
class RunData:
    """A recorded run: its trajectory arrays, ``summary.json`` and configuration."""

    path: Path
    trajectory: dict
    summary: dict
    config: Config


def load_trajectory(path, need: Iterable[str] = REQUIRED, want: Iterable[str] = ()) -> dict:
    """The arrays ``need`` (and ``want``, when present) of a ``trajectory.npz``, checked
    against the schema (shapes, dtypes, ranges); ``want=None`` reads every schema key."""
    path = Path(path)
    want = tuple(TRAJECTORY) if want is None else tuple(want)
    return read_trajectory(path, need=tuple(need), want=want)


def _no_constant(name: str):
    raise ValueError(f"{name} is not strict JSON")


def _read_json(path: Path) -> dict:
    raw = read_regular(path, MAX_SUMMARY_BYTES, RunDataError, "a summary")
    try:
        return json.loads(raw.decode("utf-8"), parse_constant=_no_constant)
    except (ValueError, RecursionError) as exc:
        raise RunDataError(f"{path}: not readable JSON ({' '.join(str(exc).split())[:120]})") \
            from None


def load_run(run_dir, need: Iterable[str] = REQUIRED, want: Iterable[str] | None = None
             ) -> RunData:
    """Read ``trajectory.npz``, ``summary.json`` and ``config.yaml`` of a run directory.

    Parameters
    ----------
    need, want : iterables of trajectory keys
        The members required and those read when present (default: every schema key);
        no other member of the archive is read.

    Raises
    ------
    RunDataError
        A file is missing, unreadable or invalid (one line naming it and the member).
    """
    d = Path(run_dir)
    if directory_problem(d):
        raise RunDataError(directory_problem(d))
    for name in ("trajectory.npz", "summary.json", "config.yaml"):
        if not (d / name).is_file():
            raise RunDataError(f"{d}: has no {name} (write one with `baitball run --out {d}`)")
    summary = check_summary(_read_json(d / "summary.json"), str(d / "summary.json"))
    try:
        cfg = load_config("paper", d / "config.yaml")
    except ConfigError as exc:
        raise RunDataError(f"{d / 'config.yaml'}: {exc}") from None
    traj = load_trajectory(d / "trajectory.npz", need, want)
    N, P = traj["prey_pos"].shape[1], traj["pred_pos"].shape[1]
    for key, n in (("n_prey", N), ("n_predators", P)):
        if summary[key] != n:
            raise RunDataError(f"{d / 'summary.json'}: {key}: {summary[key]}, but the "
                               f"trajectory has {n}: the files are of different runs")
    for key, got, n in (("prey.count", cfg.prey.count, N),
                        ("predators.count", cfg.predators.count, P)):
        if got != n:
            raise RunDataError(f"{d / 'config.yaml'}: {key}: {got}, but the trajectory "
                               f"has {n}: the files are of different runs")
    if "arena" in traj and float(traj["arena"]) != float(cfg.sim.arena):
        raise RunDataError(f"{d / 'config.yaml'}: sim.arena: {cfg.sim.arena:g}, but the "
                           f"trajectory's is {float(traj['arena']):g}: the files are of "
                           "different runs")
    from ..storage import check_marked_files
    try:
        check_marked_files(d, ("summary.json", "config.yaml", "trajectory.npz"))
    except UsageError as exc:
        raise RunDataError(str(exc)) from None
    return RunData(d, traj, summary, cfg)
