"""The schema of a run's files: ``trajectory.npz`` and ``summary.json``.

One table, :data:`TRAJECTORY`, says for every key of ``trajectory.npz`` its shape (in
the symbols ``T`` frames, ``N`` prey, ``P`` predators), its kind of dtype and the range
of its values; :data:`SUMMARY` does the same for the figures of ``summary.json`` the
tools read. The recorder writes by these tables (the tests hold its output against
them) and every reader checks what it reads against them, with one line naming the
file and the member (:class:`~baitball.errors.RunDataError`).

Archive members are read lazily: the ``.npy`` header of a member is read first and its
shape and dtype checked before any data is decompressed, and only the members a command
needs are read at all.
"""

from __future__ import annotations

import math
import struct
import zipfile
import zlib
from typing import Any, Iterable

import numpy as np

from .errors import RunDataError
from .models import events

__all__ = ["TRAJECTORY", "SUMMARY", "BASE_KEYS", "read_trajectory", "check_trajectory",
           "check_summary", "frame_bytes", "MAX_COORDINATE"]

#: Largest coordinate a reader accepts [m]: a thousand times the configuration's bound,
#: room for any flight, far from what the renderers' arithmetic cannot carry
MAX_COORDINATE = 1e9

# range names: "pos" finite coordinates; "angle", "real" finite; "nonneg" finite >= 0;
# "nonneg?" NaN or >= 0; "time" finite, 0 <= t, increasing; "event" NaN or a time of the
# run; "state" 0..4; "target" -1..N-1; "killer" -1..P-1; "sign" +-1; "arena" > 0; "any"
#: key -> (shape, dtype kind, range, meaning)
TRAJECTORY: dict[str, tuple[tuple, str, str, str]] = {
    "t": (("T",), "f", "time", "time [s]"),
    "prey_pos": (("T", "N", 2), "f", "pos", "prey positions"),
    "prey_theta": (("T", "N"), "f", "angle", "prey headings"),
    "prey_vel": (("T", "N", 2), "f", "real", "achieved velocity over the step ending at "
                 "the frame"),
    "prey_vel_cmd": (("T", "N", 2), "f", "real", "desired velocity of the navigation layer"),
    "prey_alive": (("T", "N"), "b", "any", "not killed"),
    "prey_escaped": (("T", "N"), "b", "any", "left the arena"),
    "prey_food_est": (("T", "N", 2), "f", "pos", "food estimate w_k"),
    "prey_track_err": (("T", "N"), "f", "nonneg", "RMS position tracking error over the step"),
    "prey_head_err": (("T", "N"), "f", "nonneg", "RMS heading tracking error over the step"),
    "pred_pos": (("T", "P", 2), "f", "pos", "predator positions"),
    "pred_theta": (("T", "P"), "f", "angle", "predator headings"),
    "pred_vel": (("T", "P", 2), "f", "real", "achieved velocity"),
    "pred_vel_cmd": (("T", "P", 2), "f", "real", "desired velocity"),
    "pred_state": (("T", "P"), "i", "state", "0..4 = S0 chase, S1 encircle, S2 trap, "
                   "S3 attack, RETURN"),
    "pred_cog_est": (("T", "P", 2), "f", "pos", "centre-of-gravity estimate x^g_l"),
    "pred_target": (("T", "P"), "i", "target", "prey of interest (-1 none)"),
    "pred_target_est": (("T", "P", 2), "f", "pos", "node-of-interest estimate w_l"),
    "pred_c2": (("T", "P"), "f", "sign", "encircle direction (+1 counter-clockwise)"),
    "pred_track_err": (("T", "P"), "f", "nonneg", "RMS position tracking error over the step"),
    "pred_head_err": (("T", "P"), "f", "nonneg", "RMS heading tracking error over the step"),
    "food_pos": (("T", 2), "f", "pos", "food position w_o at each frame"),
    "food_est_error": (("T",), "f", "nonneg", "mean ||w_k - w_o|| over living prey"),
    "cog_est_error": (("T",), "f", "nonneg?", "mean ||x^g_l - x^g|| over predators "
                      "(NaN: no prey left)"),
    "pred_home": (("P", 2), "f", "pos", "predator homes"),
    "food": ((2,), "f", "pos", "food position at the start"),
    "kill_time": (("N",), "f", "event", "time of each kill (NaN: not killed)"),
    "killer": (("N",), "i", "killer", "predator that killed it (-1)"),
    "escape_time": (("N",), "f", "event", "time of each escape (NaN: not escaped)"),
    "arena": ((), "f", "arena", "half side of the arena"),
}

#: Keys every renderer needs
BASE_KEYS = ("t", "prey_pos", "prey_alive", "prey_escaped", "pred_pos", "pred_state",
             "food", "arena", "kill_time", "escape_time")

#: What reading a damaged archive may raise (zlib's and struct's errors are no OSError)
_READ_ERRORS = (OSError, ValueError, EOFError, KeyError, NotImplementedError, RuntimeError,
                zipfile.BadZipFile, zipfile.LargeZipFile, zlib.error, struct.error,
                OverflowError, MemoryError)
_KINDS = {"f": ("f",), "b": ("b",), "i": ("i", "u")}
#: Bytes per value as the recorder keeps them (8 for the rest; booleans 1)
_ITEMSIZE = {"pred_state": 1}
_KIND_WORDS = {"f": "floats", "b": "booleans", "i": "integers"}


def frame_bytes(n_prey: int, n_pred: int) -> int:
    """Bytes of one recorded frame (the keys with a ``T`` axis) in memory."""
    total = 0
    for key, (shape, kind, _, _) in TRAJECTORY.items():
        if shape and shape[0] == "T":
            size = 1
            for s in shape[1:]:
                size *= {"N": n_prey, "P": n_pred}.get(s, s)
            total += size * (1 if kind == "b" else _ITEMSIZE.get(key, 8))
    return total


def _fail(where: str, key: str, problem: str):
    raise RunDataError(f"{where}: {key}: {problem}")


def _expected_shape(shape: tuple, dims: dict[str, int]) -> tuple:
    return tuple(dims.get(s, s) if isinstance(s, str) else s for s in shape)


def _check_values(where: str, key: str, a: np.ndarray, rng: str, dims: dict[str, int],
                  t_end: float) -> None:
    if a.dtype.kind == "f":
        nan = np.isnan(a)
        if np.isinf(a).any():
            _fail(where, key, "holds an infinite value")
        if rng not in ("nonneg?", "event") and nan.any():
            _fail(where, key, "holds NaN")
        v = a[~nan]
    else:
        v = a
    if not v.size:
        return
    lo, hi = v.min(), v.max()

    def within(low, high, what):
        if lo < low or hi > high:
            _fail(where, key, f"values must be {what}, found {lo if lo < low else hi!r}")

    if rng == "pos":
        within(-MAX_COORDINATE, MAX_COORDINATE, f"within +-{MAX_COORDINATE:g} m")
    elif rng in ("nonneg", "nonneg?"):
        within(0, math.inf, ">= 0")
    elif rng == "time":
        within(0, math.inf, ">= 0")
        if a.size > 1 and not (np.diff(a) > 0).all():
            _fail(where, key, "times must increase from frame to frame")
    elif rng == "event":
        within(0, t_end + 1e-9 * max(1.0, t_end), f"times of the run (0..{t_end:g} s)")
    elif rng == "state":
        within(0, 4, "predator states 0..4")
    elif rng == "target":
        within(-1, dims["N"] - 1, f"-1 or a prey 0..{dims['N'] - 1}")
    elif rng == "killer":
        within(-1, dims["P"] - 1, f"-1 or a predator 0..{dims['P'] - 1}")
    elif rng == "sign":
        if not np.isin(v, (-1.0, 1.0)).all():
            _fail(where, key, "values must be +1 or -1")
    elif rng == "arena":
        within(np.nextafter(0, 1), MAX_COORDINATE, f"> 0 and <= {MAX_COORDINATE:g}")


def check_array(where: str, key: str, a: Any, dims: dict[str, int], t_end: float) -> np.ndarray:
    """One member against :data:`TRAJECTORY`; returns it (floats as float64)."""
    shape, kind, rng, _ = TRAJECTORY[key]
    if not isinstance(a, np.ndarray):
        _fail(where, key, "not an array")
    if a.dtype.kind not in _KINDS[kind]:
        _fail(where, key, f"expected {_KIND_WORDS[kind]}, got dtype {a.dtype}")
    want = _expected_shape(shape, dims)
    if key == "arena" and a.shape == (1,):  # a 0-d array may come back 1-d
        a = a.reshape(())
    if a.shape != want:
        _fail(where, key, f"expected shape {want}, got {a.shape}")
    if kind == "f":
        a = a.astype(np.float64, copy=False)
    elif kind == "i":
        if a.dtype.kind == "u" and a.size and a.max() > np.iinfo(np.int64).max:
            _fail(where, key, "integers too large")
        a = a.astype(np.int64, copy=False)
    _check_values(where, key, a, rng, dims, t_end)
    return a


def check_trajectory(traj: dict, where: str = "trajectory",
                     keys: Iterable[str] | None = None) -> dict:
    """Check the arrays of a trajectory (all its schema keys, or ``keys``); returns them
    checked, floats as float64 and ``arena`` 0-d."""
    keys = [k for k in (keys if keys is not None else TRAJECTORY) if k in traj]
    for k in BASE_KEYS:
        if k not in traj:
            _fail(where, k, "missing")
    dims = _dims(where, {k: (traj[k].shape if isinstance(traj[k], np.ndarray) else None)
                         for k in ("t", "prey_pos", "pred_pos")})
    t = check_array(where, "t", traj["t"], dims, 0.0)
    out = {"t": t}
    for k in keys:
        if k != "t":
            out[k] = check_array(where, k, traj[k], dims, float(t[-1]))
    _check_masks(where, out)
    return out


def _dims(where: str, shapes: dict[str, tuple | None]) -> dict[str, int]:
    t, x, xp = shapes["t"], shapes["prey_pos"], shapes["pred_pos"]
    if t is None or len(t) != 1 or t[0] < 1:
        _fail(where, "t", f"expected shape (T,) with T >= 1, got {t}")
    for key, s in (("prey_pos", x), ("pred_pos", xp)):
        if s is None or len(s) != 3 or s[2] != 2 or s[1] < 1:
            _fail(where, key, f"expected shape (T, count >= 1, 2), got {s}")
    return {"T": t[0], "N": x[1], "P": xp[1]}


def _check_masks(where: str, out: dict) -> None:
    alive, esc = out.get("prey_alive"), out.get("prey_escaped")
    if alive is not None and esc is not None and (esc & ~alive).any():
        _fail(where, "prey_escaped", "a killed prey is also marked escaped")


# -- reading an archive -----------------------------------------------------------------

def _member_header(zf: zipfile.ZipFile, name: str):
    with zf.open(name) as f:
        version = np.lib.format.read_magic(f)
        if version == (1, 0):
            return np.lib.format.read_array_header_1_0(f, max_header_size=10_000)
        return np.lib.format.read_array_header_2_0(f, max_header_size=10_000)


#: Most bytes the members read from one ``trajectory.npz`` may take in memory, by their
#: headers, checked before any is decompressed: a small archive of zeros may stand for
#: gigabytes (20 M frames in 23 MB). 1 GiB is some 3 M frames of the paper's team.
MAX_READ_BYTES = 1 << 30


def read_trajectory(path, need: Iterable[str] = BASE_KEYS, want: Iterable[str] = (),
                    max_bytes: int = MAX_READ_BYTES) -> dict:
    """The members ``need`` (required) and ``want`` (if present) of a ``trajectory.npz``,
    each checked against :data:`TRAJECTORY`; no other member is read, and none when
    together they would take more than ``max_bytes`` (:data:`MAX_READ_BYTES`).

    Raises
    ------
    RunDataError
        One line naming the file and the member.
    """
    where = str(path)
    keys = list(dict.fromkeys(["t", "prey_pos", "pred_pos", *need, *want]))
    required = set(need) | {"t", "prey_pos", "pred_pos"}
    try:
        zf = zipfile.ZipFile(path)
    except _READ_ERRORS as exc:
        raise RunDataError(f"{where}: not an .npz archive ({' '.join(str(exc).split())[:120]})"
                           ) from None
    with zf:
        names = set(zf.namelist())
        headers = {}
        for k in keys:
            if f"{k}.npy" not in names:
                if k in required:
                    _fail(where, k, "missing")
                continue
            try:
                shape, fortran, dtype = _member_header(zf, f"{k}.npy")
            except _READ_ERRORS as exc:
                _fail(where, k, f"not a readable array ({' '.join(str(exc).split())[:120]})")
            if dtype.hasobject or dtype.fields is not None:
                _fail(where, k, f"expected plain numbers, got dtype {dtype}")
            headers[k] = (shape, dtype)
        dims = _dims(where, {k: headers[k][0] for k in ("t", "prey_pos", "pred_pos")})
        total = 0
        for k, (shape, dtype) in headers.items():
            want_shape = _expected_shape(TRAJECTORY[k][0], dims)
            if tuple(shape) != want_shape and not (k == "arena" and tuple(shape) == (1,)):
                _fail(where, k, f"expected shape {want_shape}, got {tuple(shape)}")
            total += int(np.prod(shape, dtype=np.int64)) * dtype.itemsize
        if total > max_bytes:
            raise RunDataError(f"{where}: the members needed take {total / 2**20:,.0f} MB "
                               f"({dims.get('T', '?')} frames), more than a reader takes "
                               f"({max_bytes / 2**20:,.0f} MB)")
        arrays = {}
        for k in headers:
            try:
                with zf.open(f"{k}.npy") as f:
                    arrays[k] = np.lib.format.read_array(f, allow_pickle=False)
            except _READ_ERRORS as exc:
                _fail(where, k, f"not a readable array ({' '.join(str(exc).split())[:120]})")
    return check_trajectory(arrays, where, keys=list(arrays))


# -- summary.json -------------------------------------------------------------------------

END_REASONS = events.END_REASONS[events.RESOLVED:]  # a finished run's


def _is_int(v) -> bool:
    return isinstance(v, int) and not isinstance(v, bool)


def _is_num(v) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)


#: figure -> (check, what it must be)
SUMMARY: dict[str, tuple[Any, str]] = {
    "seed": (lambda v: _is_int(v) and v >= 0, "an integer >= 0"),
    "n_prey": (lambda v: _is_int(v) and v >= 1, "an integer >= 1"),
    "n_predators": (lambda v: _is_int(v) and v >= 1, "an integer >= 1"),
    "killed": (lambda v: _is_int(v) and v >= 0, "an integer >= 0"),
    "escaped": (lambda v: _is_int(v) and v >= 0, "an integer >= 0"),
    "alive": (lambda v: _is_int(v) and v >= 0, "an integer >= 0"),
    "t_end": (lambda v: _is_num(v) and v >= 0, "a finite number >= 0"),
    "steps": (lambda v: _is_int(v) and v >= 0, "an integer >= 0"),
    "end_reason": (lambda v: v in END_REASONS, f"one of {', '.join(END_REASONS)}"),
    "attacks": (lambda v: _is_int(v) and v >= 0, "an integer >= 0"),
    "mode": (lambda v: isinstance(v, str) and len(v) < 40, "a mode name"),
    "controller": (lambda v: isinstance(v, str) and len(v) < 40, "a controller name"),
    "version": (lambda v: isinstance(v, str) and len(v) < 40, "a version"),
    "kill_times": (lambda v: isinstance(v, list) and all(_is_num(x) for x in v),
                   "a list of numbers"),
    "escape_times": (lambda v: isinstance(v, list) and all(_is_num(x) for x in v),
                     "a list of numbers"),
}
#: figures every summary has
SUMMARY_REQUIRED = ("seed", "n_prey", "n_predators", "killed", "escaped", "alive", "t_end",
                    "steps", "end_reason", "attacks")


def check_summary(s: Any, where: str = "summary.json",
                  required: Iterable[str] = SUMMARY_REQUIRED) -> dict:
    """Check the figures of a summary; returns it. Raises RunDataError naming the key."""
    if not isinstance(s, dict):
        raise RunDataError(f"{where}: not a JSON object")
    for k in required:
        if k not in s:
            _fail(where, k, "missing")
    for k, (ok, what) in SUMMARY.items():
        if k in s and not ok(s[k]):
            _fail(where, k, f"must be {what}, got {str(s[k])[:40]!r}")
    if all(k in s for k in ("killed", "escaped", "alive", "n_prey")) and \
            s["killed"] + s["escaped"] + s["alive"] != s["n_prey"]:
        _fail(where, "killed", "killed + escaped + alive must equal n_prey")
    return s
