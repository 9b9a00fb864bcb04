"""Run episodes, record their trajectories and write results safely.

``simulate`` drives the engine over a batch until every episode ends, recording one
frame per navigation step, within a budget of steps and of recorded bytes checked before
it starts (:func:`check_budget`), the state guarded against NaN and infinity (the
engine's Runner); ``write_run`` writes ``summary.json``, ``trajectory.npz`` and
``config.yaml`` into a staging directory that replaces the run directory whole
(:func:`baitball.storage.staged_dir`), so a failed or interrupted write leaves the
previous run exactly as it was. The npz is written with fixed zip timestamps: the same
seed gives the same bytes.

The keys below are :data:`baitball.schema.TRAJECTORY`, which readers check.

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
food_pos            (T, 2)        food position w_o at each frame (it may move)
food_est_error      (T,)          mean ||w_k - w_o|| over living prey
cog_est_error       (T,)          mean ||x^g_l - x^g|| over predators (NaN: no prey left)
pred_home           (P, 2)        predator homes
food                (2,)          food position at the start
kill_time           (N,)          time of each kill (NaN: not killed)
killer              (N,)          predator that killed it (-1)
escape_time         (N,)          time of each escape (NaN: not escaped)
arena               ()            half side of the arena
==================  ============  ===================================================
"""

from __future__ import annotations

import io
import json
import math
import zipfile
from dataclasses import dataclass
from pathlib import Path
from typing import Callable, Optional

import numpy as np

from .config import Config, dump_yaml
from .engine import (BACKENDS, Actions, Decision, Runner, advance, check_finite,
                     check_pairs, decide, init)
from .errors import BudgetError, NonFiniteError
from .geometry import norm
from .metrics import Monitor, food_estimate_error, summary
from .models.events import in_play
from .engine.layout import RECORDED
from .engine.state import State
from .schema import frame_bytes
from .seeds import check_seeds
from .storage import atomic_write, file_mode, staged_dir

__all__ = ["Run", "simulate", "check_budget", "write_run", "atomic_write", "npz_bytes",
           "json_bytes", "MAX_STEPS", "MAX_RECORD_MB"]

#: Default budget of steps an episode may take (``ceil(t_max / dt)``, the most it can
#: take), raised with ``--max-steps`` or ``max_steps=``
MAX_STEPS = 10_000_000
#: Default budget of a recorded trajectory in memory [MB], raised with
#: ``--max-record-mb`` or ``max_record_mb=``: what the readers take
#: (``schema.MAX_READ_BYTES``), so that every run recorded within it can be read back
MAX_RECORD_MB = 1024
#: Rough cost of one agent-step on one core [s], for the time in a budget's message
#: (the paper episode: point-mass 1.8 us, unicycle with 10 sub-steps 4 us)
_AGENT_STEP_S = {"point-mass": 1.8e-6, "unicycle": 4.0e-6}


def _duration(seconds: float) -> str:
    if seconds < 120:
        return f"{seconds:.0f} s"
    if seconds < 7200:
        return f"{seconds / 60:.0f} min"
    if seconds < 172800:
        return f"{seconds / 3600:.1f} h"
    return f"{seconds / 86400:.0f} days"


def megabytes(mb: float) -> str:
    """``mb`` as a message prints it: whole megabytes, three digits below ten."""
    return f"{mb:,.0f}" if mb >= 10 else f"{mb:.3g}"


def check_budget(cfg: Config, episodes: int = 1, record: bool = True,
                 max_steps: int | None = None, max_record_mb: float | None = None) -> dict:
    """Refuse, before any work, a batch beyond its budget of steps or recorded bytes.

    The steps of an episode are at most ``ceil(t_max / dt)``; a recorded trajectory
    keeps one frame a step (:func:`baitball.schema.frame_bytes`) for each of the
    ``episodes``. Returns the estimate: ``steps``, ``record_mb``, ``seconds`` (rough).

    Raises
    ------
    BudgetError
        One line with the estimate, the budget, the option that raises it and the
        time the work would take.
    MemoryError
        Teams whose pairs no step can hold (the engine's own limit).
    """
    max_steps = MAX_STEPS if max_steps is None else max_steps
    max_record_mb = MAX_RECORD_MB if max_record_mb is None else max_record_mb
    N, P = cfg.prey.count, cfg.predators.count
    check_pairs(N, P)  # the engine's own refusal, before any estimate
    steps = math.ceil(cfg.sim.t_max / cfg.sim.dt)
    seconds = steps * episodes * (N + P) * _AGENT_STEP_S[cfg.sim.mode]
    record_mb = (steps + 1) * episodes * frame_bytes(N, P) / 2 ** 20 if record else 0.0
    if steps > max_steps:
        raise BudgetError(f"sim.t_max / sim.dt = {steps:,} steps an episode, over the "
                          f"budget of {max_steps:,} (raise it with --max-steps, or "
                          f"max_steps=): about {_duration(seconds)} of work for "
                          f"{episodes} episode{'s' if episodes != 1 else ''} of "
                          f"{N + P} agents")
    if record_mb > max_record_mb:
        raise BudgetError(f"the recorded trajectory would take {megabytes(record_mb)} MB "
                          f"({steps + 1:,} frames of {N} prey and {P} predators), over the "
                          f"budget of {max_record_mb:g} MB (raise it with --max-record-mb, "
                          f"or max_record_mb=; lower sim.t_max or raise sim.dt): about "
                          f"{_duration(seconds)} of work")
    return {"steps": steps, "record_mb": record_mb, "seconds": seconds}


def _frame(cfg: Config, st: State) -> dict[str, np.ndarray]:
    N = st.n_prey
    out = {"t": st.t.copy()}
    for key, (field, group) in RECORDED.items():
        a = getattr(st, field)
        if group == "prey":
            a = a[:, :N]
        elif group == "pred":
            a = a[:, N:]
        out[key] = a.copy()
    x = st.prey_pos
    out["food_est_error"] = food_estimate_error(st)
    active = in_play(st.alive, st.escaped)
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
             backend: str = "auto", max_steps: int | None = None,
             max_record_mb: float | None = None,
             pilot: Callable[[State, Decision], Actions] | None = None) -> list[Run]:
    """Run a batch of episodes to their end, one per seed.

    Parameters
    ----------
    cfg : Config
        The validated configuration, shared by the batch.
    seeds : int or list of int
        One seed per episode; the batch size is ``len(seeds)``. A seed is any
        non-negative integer (:func:`baitball.seeds.check_seed`); no seeds give no runs,
        on every backend.
    record : bool
        Keep one frame per step (False for sweeps: only the summaries).
    progress : callable, optional
        Called with the fraction of simulated time done, after every step.
    backend : {"auto", "fast", "sparse"}
        How neighbours are found (:func:`baitball.engine.init`); the results are the
        same.
    max_steps, max_record_mb : optional
        The budget (:func:`check_budget`; defaults :data:`MAX_STEPS`,
        :data:`MAX_RECORD_MB`).
    pilot : callable, optional
        ``pilot(state, decision)`` gives, before each step moves anything, the
        :class:`~baitball.engine.Actions` that replace some vehicles' built-in commands
        (a learned policy: :class:`baitball.learning.team.Pilot`); None flies the model.

    Returns
    -------
    list of Run, in the order of ``seeds``.

    Raises
    ------
    BudgetError
        Before any work, for a batch beyond its budget.
    NonFiniteError
        A state value went NaN or infinite: the line names the quantity, the agent, the
        time and the episode's seed.
    """
    seeds = check_seeds(seeds)
    if backend not in BACKENDS:
        raise ValueError(f"backend {backend!r}: expected one of {BACKENDS}")
    if not seeds:
        return []
    check_budget(cfg, len(seeds), record, max_steps, max_record_mb)
    try:
        st, mon, frames = _play(cfg, seeds, record, progress, backend, pilot)
    except NonFiniteError as exc:
        row = getattr(exc, "row", None)
        if row is None:
            raise
        raise NonFiniteError(f"{exc.detail} in the episode of seed {seeds[row]}: the "
                             "configuration takes the model beyond what float64 carries"
                             ) from None
    return [Run(int(seed), cfg, summary(cfg, st, mon, b, seed),
                _trajectory(cfg, st, frames, b) if record else None)
            for b, seed in enumerate(seeds)]


def _play(cfg, seeds, record, progress, backend, pilot):
    # the batch to its end: the last state, its monitor and the frames (or None)
    eng, st = init(cfg, seeds, backend=backend)
    mon = Monitor(cfg, st)
    frames = [_frame(cfg, st)] if record else None
    run = Runner(eng, st)  # two states in turn: no allocation per step
    st = run.state
    while not st.done.all():
        if pilot is None:
            old, st = st, run.step()
        else:
            old, dec = st, decide(eng, st)
            st = advance(eng, old, dec, pilot(old, dec))
        mon.update(old, st)
        if record:
            frames.append(_frame(cfg, st))
        if progress is not None:
            progress(float(np.min(np.where(st.done, cfg.sim.t_max, st.t))) / cfg.sim.t_max)
    if pilot is None:
        run.check()
    else:
        check_finite(st)
    return st, mon, frames


def _trajectory(cfg, st, frames, b) -> dict:
    # episode b's frames as one array per quantity, with its events
    T = int(st.steps[b]) + 1
    traj = {k: np.stack([f[k][b] for f in frames[:T]]) for k in frames[0]}
    traj.update(pred_home=st.home[b].copy(), food=traj["food_pos"][0].copy(),
                kill_time=st.kill_time[b].copy(), killer=st.killer[b].copy(),
                escape_time=st.escape_time[b].copy(),
                arena=np.asarray(cfg.sim.arena, dtype=float))
    return traj


# -- writing --------------------------------------------------------------------------

_file_mode = file_mode  # the name the renderers import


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


def write_run(run: Run, out: Path, extra: Callable[[Path], None] | None = None) -> None:
    """Write the run directory ``out`` whole: ``summary.json``, ``trajectory.npz`` and
    ``config.yaml``, then whatever ``extra(directory)`` adds (figures...), into a staging
    directory that replaces ``out`` at the end (:func:`baitball.storage.staged_dir`).

    The caller holds ``out``'s lock (:class:`baitball.storage.DirLock`). On any failure
    ``out`` is left exactly as it was.
    """
    with staged_dir(out) as d:
        (d / "config.yaml").write_bytes(dump_yaml(run.config).encode())
        if run.trajectory is not None:
            (d / "trajectory.npz").write_bytes(npz_bytes(run.trajectory))
        (d / "summary.json").write_bytes(json_bytes(run.summary))
        if extra is not None:
            extra(d)
