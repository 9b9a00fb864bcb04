"""Run episodes, record their trajectories and write results safely.

``simulate`` drives the engine over a batch until every episode ends, recording one
frame per navigation step; ``write_run`` writes ``summary.json``, ``trajectory.npz`` and
``config.yaml``, each to a temporary file renamed into place, so an interrupted or
failed write never leaves a damaged file. The npz is written with fixed zip timestamps:
the same seed gives the same bytes.

Keys of ``trajectory.npz`` (``T`` frames, one per step plus the start; ``N`` prey,
``P`` predators):

==================  ============  ===================================================
key                 shape         meaning
==================  ============  ===================================================
t                   (T,)          time [s]
prey_pos            (T, N, 2)     prey positions
prey_theta          (T, N)        prey headings
prey_vel            (T, N, 2)     achieved velocity over the step ending at the frame
prey_vel_cmd        (T, N, 2)     desired velocity of the navigation layer
prey_alive          (T, N)        not killed
prey_escaped        (T, N)        left the arena
prey_food_est       (T, N, 2)     food estimate w_k
prey_track_err      (T, N)        RMS position tracking error over the step (unicycle)
prey_head_err       (T, N)        RMS heading tracking error over the step (unicycle)
pred_pos            (T, P, 2)     predator positions
pred_theta          (T, P)        predator headings
pred_vel            (T, P, 2)     achieved velocity
pred_vel_cmd        (T, P, 2)     desired velocity
pred_state          (T, P)        0..4 = S0 chase, S1 encircle, S2 trap, S3 attack, RETURN
pred_cog_est        (T, P, 2)     centre-of-gravity estimate x^g_l
pred_target         (T, P)        prey of interest (-1 none)
pred_target_est     (T, P, 2)     node-of-interest estimate w_l
pred_c2             (T, P)        encircle direction (+1 counter-clockwise)
pred_track_err      (T, P)        RMS position tracking error over the step
pred_head_err       (T, P)        RMS heading tracking error over the step
food_est_error      (T,)          mean ||w_k - food|| over living prey
cog_est_error       (T,)          mean ||x^g_l - x^g|| over predators (NaN: no prey left)
pred_home           (P, 2)        predator homes
food                (2,)          food position
kill_time           (N,)          time of each kill (NaN: not killed)
killer              (N,)          predator that killed it (-1)
escape_time         (N,)          time of each escape (NaN: not escaped)
arena               ()            half side of the arena
==================  ============  ===================================================
"""

from __future__ import annotations

import io
import json
import os
import tempfile
import zipfile
from dataclasses import dataclass
from pathlib import Path
from typing import Callable, Optional

import numpy as np

from .config import Config, dump_yaml
from .engine import Runner, init
from .geometry import norm
from .metrics import Monitor, summary
from .engine.state import State

_FRAME = {  # npz key -> (state field, group)
    "prey_pos": ("pos", "prey"), "prey_theta": ("theta", "prey"),
    "prey_vel": ("vel", "prey"), "prey_vel_cmd": ("vel_cmd", "prey"),
    "prey_alive": ("alive", None), "prey_escaped": ("escaped", None),
    "prey_food_est": ("w", None),
    "prey_track_err": ("err_pos", "prey"), "prey_head_err": ("err_head", "prey"),
    "pred_pos": ("pos", "pred"), "pred_theta": ("theta", "pred"),
    "pred_vel": ("vel", "pred"), "pred_vel_cmd": ("vel_cmd", "pred"),
    "pred_state": ("mode", None), "pred_cog_est": ("xg", None),
    "pred_target": ("target", None), "pred_target_est": ("wp", None), "pred_c2": ("c2", None),
    "pred_track_err": ("err_pos", "pred"), "pred_head_err": ("err_head", "pred"),
}


def _frame(cfg: Config, st: State) -> dict[str, np.ndarray]:
    N = st.n_prey
    out = {"t": st.t.copy()}
    for key, (field, group) in _FRAME.items():
        a = getattr(st, field)
        if group == "prey":
            a = a[:, :N]
        elif group == "pred":
            a = a[:, N:]
        out[key] = a.copy()
    food = np.asarray(cfg.food.position, dtype=float)
    x = st.prey_pos
    alive = st.alive
    n_alive = np.maximum(alive.sum(axis=1), 1)
    out["food_est_error"] = np.where(alive, norm(st.w - food), 0.0).sum(axis=1) / n_alive
    active = alive & ~st.escaped
    n_act = active.sum(axis=1)
    cog = np.where(active[..., None], x, 0.0).sum(axis=1) / np.maximum(n_act, 1)[:, None]
    err = norm(st.xg - cog[:, None]).mean(axis=1)
    out["cog_est_error"] = np.where(n_act > 0, err, np.nan)
    return out


@dataclass
class Run:
    """One finished episode: its seed, figures and (optionally) trajectory."""

    seed: int
    config: Config
    summary: dict
    trajectory: Optional[dict[str, np.ndarray]]


def simulate(cfg: Config, seeds: list[int] | int, record: bool = True,
             progress: Callable[[float], None] | None = None,
             backend: str = "auto") -> list[Run]:
    """Run a batch of episodes to their end, one per seed.

    Parameters
    ----------
    cfg : Config
        The validated configuration, shared by the batch.
    seeds : int or list of int
        One seed per episode; the batch size is ``len(seeds)``.
    record : bool
        Keep one frame per step (False for sweeps: only the summaries).
    progress : callable, optional
        Called with the fraction of simulated time done, after every step.
    backend : {"auto", "fast", "sparse"}
        How neighbours are found (:func:`baitball.engine.init`); the results are the
        same.

    Returns
    -------
    list of Run, in the order of ``seeds``.
    """
    seeds = [seeds] if np.isscalar(seeds) else list(seeds)
    eng, st = init(cfg, seeds, backend=backend)
    mon = Monitor(cfg, st)
    frames = [_frame(cfg, st)] if record else None
    run = Runner(eng, st)  # two states in turn: no allocation per step
    st = run.state
    while not st.done.all():
        old, st = st, run.step()
        mon.update(old, st)
        if record:
            frames.append(_frame(cfg, st))
        if progress is not None:
            progress(float(np.min(np.where(st.done, cfg.sim.t_max, st.t))) / cfg.sim.t_max)
    runs = []
    for b, seed in enumerate(seeds):
        traj = None
        if record:
            T = int(st.steps[b]) + 1
            traj = {k: np.stack([f[k][b] for f in frames[:T]]) for k in frames[0]}
            traj.update(pred_home=st.home[b].copy(),
                        food=np.asarray(cfg.food.position, dtype=float),
                        kill_time=st.kill_time[b].copy(), killer=st.killer[b].copy(),
                        escape_time=st.escape_time[b].copy(),
                        arena=np.asarray(cfg.sim.arena, dtype=float))
        runs.append(Run(int(seed), cfg, summary(cfg, st, mon, b, seed), traj))
    return runs


# -- writing --------------------------------------------------------------------------

def _file_mode() -> int:
    """Permissions of a new file under the current umask (mkstemp makes 0600)."""
    mask = os.umask(0)
    os.umask(mask)
    return 0o666 & ~mask


def atomic_write(path: Path, data: bytes) -> None:
    """Write ``data`` to ``path`` through a temporary file and a rename."""
    path = Path(path)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    try:
        with os.fdopen(fd, "wb") as f:
            f.write(data)
        os.chmod(tmp, _file_mode())
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise


def npz_bytes(arrays: dict[str, np.ndarray]) -> bytes:
    """A compressed ``.npz`` archive with fixed timestamps (reproducible bytes)."""
    buf = io.BytesIO()
    with zipfile.ZipFile(buf, "w", compression=zipfile.ZIP_DEFLATED) as zf:
        for key in sorted(arrays):
            arr = io.BytesIO()
            np.lib.format.write_array(arr, np.asarray(arrays[key]), allow_pickle=False)
            info = zipfile.ZipInfo(f"{key}.npy", date_time=(1980, 1, 1, 0, 0, 0))
            info.compress_type = zipfile.ZIP_DEFLATED
            zf.writestr(info, arr.getvalue())
    return buf.getvalue()


def json_bytes(obj) -> bytes:
    return (json.dumps(obj, indent=2, allow_nan=False) + "\n").encode()


def write_run(run: Run, out: Path) -> None:
    """Write ``summary.json``, ``trajectory.npz`` and ``config.yaml`` into ``out``."""
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    atomic_write(out / "config.yaml", dump_yaml(run.config).encode())
    if run.trajectory is not None:
        atomic_write(out / "trajectory.npz", npz_bytes(run.trajectory))
    atomic_write(out / "summary.json", json_bytes(run.summary))
