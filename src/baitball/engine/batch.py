"""The batch: the kernels over a batch's episodes, threads, noise, packed states.

The engine's machinery around :mod:`.kernel`: each episode of a batch is stepped by
``decide_episode`` and ``advance_episode`` with its own noise stream, on ``THREADS``
threads for large batches; finished episodes are skipped and keep their rows. The
``sparse`` backend finds each episode's neighbours through Verlet lists kept here, and
draws noise only for the pairs in range.
"""

from __future__ import annotations

import math
import os

import numpy as np
from numba import njit

from ..geometry import clip_norm
from ..models import estimation
from . import streams
from .kernel import advance_episode, decide_episode, neighbour_radius
from .neighbours import make_grid, moved_far, prey_pairs, structures, structures_listed
from .state import Actions, Decision, State

#: Prey counts from which neighbours are found with cell lists rather than all pairs.
#: Either way the neighbour lists are the same, sorted by index: only the cost differs.
CELL_THRESHOLD = 64
#: Episodes per thread below which a batch runs on one thread.
PARALLEL_THRESHOLD = 8


@njit(cache=True, nogil=True)
def _decide_range(b0, b1, use_cells, p, rng, N, P, done, *arrays):
    # the dense backend: each episode draws the reference's noise layout, in its
    # own stream, then decides
    pos, alive, escaped = arrays[0], arrays[2], arrays[3]
    noise = np.empty(2 * N + 4 * N * P + 4 * P)
    for b in range(b0, b1):
        if not done[b]:
            streams.fill(rng, b, noise, 0, noise.shape[0])
            ptr, idx, pd_, sptr, sidx, sflag, n_det = structures(
                use_cells, neighbour_radius(p), p.prey_r_d, p.predators_r_sense, pos[b, :N],
                alive[b], escaped[b], pos[b, N:])
            decide_episode(b, True, p, noise, 0, N, P, ptr, idx, pd_,
                        sptr, sidx, sflag, n_det, *arrays)

@njit(cache=True)
def _decide_with(b, p, noise, noff, N, P, ptr, idx, pd_, sptr, sidx,
                 sflag, n_det, *arrays):
    decide_episode(b, False, p, noise, noff[b], N, P, ptr, idx, pd_, sptr,
                sidx, sflag, n_det, *arrays)

@njit(cache=True, nogil=True)
def _advance_range(b0, b1, unicycle, use_cells, p, N, P, done, *arrays):
    for b in range(b0, b1):
        if not done[b]:
            advance_episode(b, unicycle, use_cells, p, N, P, *arrays)

@njit(cache=True, nogil=True)
def _step_range(b0, b1, use_cells, p, rng, N, P, done, *arrays):
    # decide then advance: the point-mass step needs no numpy in between (its
    # heading, numpy's arctan2, is set afterwards). arrays: _decided(...), then
    # _advance_one's arguments that _decided does not hold (kernels.step)
    dec, rest = arrays[:_N_DECIDED], arrays[_N_DECIDED:]
    pos, alive, escaped, home, v = dec[0], dec[2], dec[3], dec[18], dec[37]
    _decide_range(b0, b1, use_cells, p, rng, N, P, done, *dec)
    active = np.empty(alive.shape, dtype=np.bool_)
    for b in range(b0, b1):
        for k in range(N):
            active[b, k] = alive[b, k] and not escaped[b, k]
    z2, zm, zr = np.zeros((1, 1)), np.zeros((1, 1), dtype=np.bool_), np.zeros((1, 1, 2))
    _advance_range(b0, b1, False, use_cells, p, N, P, done, pos, rest[0],
                   rest[1], alive, escaped, active, v, z2, z2, zm, zr, False, home,
                   *rest[2:])

# --- packed states: each field a view of one buffer per dtype (engine.Runner) ------

@njit(cache=True)
def _cut(buf, o, shape):
    # the next field of a buffer: a view of ``shape`` at offset o, and the next offset
    n = 1
    for d in shape:
        n *= d
    return buf[o:o + n].reshape(shape), o + n

@njit(cache=True)
def _unpack(f, i, c, s, B, N, P):
    """The fields of a packed state (kernels.PACKED order), as views of its buffers;
    the alarm memory as (B, N * P) entries ``k * P + p``, as the kernels read it."""
    M = N + P
    t, o = _cut(f, 0, (B,))
    pos, o = _cut(f, o, (B, M, 2))
    theta, o = _cut(f, o, (B, M))
    vel, o = _cut(f, o, (B, M, 2))
    vel_cmd, o = _cut(f, o, (B, M, 2))
    theta_d, o = _cut(f, o, (B, M))
    err_pos, o = _cut(f, o, (B, M))
    err_head, o = _cut(f, o, (B, M))
    track_sq, o = _cut(f, o, (B, M, 2))
    track_n, o = _cut(f, o, (B, M))
    kill_time, o = _cut(f, o, (B, N))
    escape_time, o = _cut(f, o, (B, N))
    w, o = _cut(f, o, (B, N, 2))
    vg, o = _cut(f, o, (B, N, 2))
    alarm_pos, o = _cut(f, o, (B, N * P, 2))
    alarm_ttl, o = _cut(f, o, (B, N * P))
    t_entered, o = _cut(f, o, (B, P))
    c2, o = _cut(f, o, (B, P))
    wp, o = _cut(f, o, (B, P, 2))
    vw, o = _cut(f, o, (B, P, 2))
    xg, o = _cut(f, o, (B, P, 2))
    home, o = _cut(f, o, (B, P, 2))
    steps, o = _cut(i, 0, (B,))
    rr, o = _cut(i, o, (B,))
    attacks, o = _cut(i, o, (B,))
    killer, o = _cut(i, o, (B, N))
    target, o = _cut(i, o, (B, P))
    trap, o = _cut(i, o, (B, P))
    kills, o = _cut(i, o, (B, P))
    done, o = _cut(c, 0, (B,))
    alive, o = _cut(c, o, (B, N))
    escaped, o = _cut(c, o, (B, N))
    end_reason, o = _cut(s, 0, (B,))
    mode, o = _cut(s, o, (B, P))
    return (t, pos, theta, vel, vel_cmd, theta_d, err_pos, err_head, track_sq, track_n,
            kill_time, escape_time, w, vg, alarm_pos, alarm_ttl, t_entered, c2, wp, vw,
            xg, home, steps, rr, attacks, killer, target, trap, kills, done, alive,
            escaped, end_reason, mode)

@njit(cache=True, nogil=True)
def _step_packed(b0, b1, use_cells, p, rng, B, N, P, fa, ia, ca, sa, fb, ib, cb,
                 sb, turn):
    # _step_range on packed states: eight buffers through the dispatcher, not 77 arrays
    (t, pos, theta, vel, vel_cmd, theta_d, err_pos, err_head, track_sq, track_n,
     kill_time, escape_time, w, vg, alarm_pos, alarm_ttl, t_entered, c2, wp, vw, xg,
     home, steps, rr, attacks, killer, target, trap, kills, done, alive, escaped,
     end_reason, mode) = _unpack(fa, ia, ca, sa, B, N, P)
    (o_t, o_pos, o_theta, o_vel, o_vel_cmd, o_theta_d, o_err_pos, o_err_head, o_track_sq,
     o_track_n, o_kill_time, o_escape_time, o_w, o_vg, o_alarm_pos, o_alarm_ttl,
     o_t_entered, o_c2, o_wp, o_vw, o_xg, o_home, o_steps, o_rr, o_attacks, o_killer,
     o_target, o_trap, o_kills, o_done, o_alive, o_escaped, o_end_reason,
     o_mode) = _unpack(fb, ib, cb, sb, B, N, P)
    no_key, no_count = np.full((1, 1), -1, dtype=np.int64), np.zeros(1, dtype=np.int64)
    _step_range(b0, b1, use_cells, p, rng, N, P, done,
                pos, vel, alive, escaped, t, w, vg, alarm_pos, alarm_ttl, no_key, mode,
                t_entered, c2, target, trap, wp, vw, xg, home, kills, rr, attacks,
                o_w, o_vg, o_alarm_pos, o_alarm_ttl, no_key, o_mode, o_t_entered, o_c2,
                o_target, o_trap, o_wp, o_vw, o_xg, o_rr, o_attacks, o_vel_cmd, no_count,
                theta, theta_d, track_sq, track_n, kill_time, killer, escape_time, steps,
                o_pos, o_theta, o_theta_d, o_err_pos, o_err_head, o_track_sq, o_track_n,
                o_alive, o_escaped, o_kill_time, o_killer, o_escape_time, o_kills,
                o_end_reason, o_done, o_t, o_steps, o_vel, o_vel_cmd, turn)


# --- Python side ------------------------------------------------------------------------

# the behaviours' State fields, in the order of _decide_one's outputs
_MEMORY = ("w", "vg", "alarm_pos", "alarm_ttl", "alarm_key", "mode", "t_entered", "c2",
           "target", "trap", "wp", "vw", "xg", "rr", "attacks")
# the State fields advance writes, in the order of _advance_one's outputs
_MOVED = ("pos", "theta", "theta_d", "err_pos", "err_head", "track_sq", "track_n", "alive",
          "escaped", "kill_time", "killer", "escape_time", "kills", "end_reason", "done", "t",
          "steps", "vel", "vel_cmd")
_N_DECIDED = 39  # len(_decided(...)), the first of _step_range's arrays
# placeholders for the arguments a kernel does not read in this configuration
_NO_KEY, _NO_COUNT = np.full((1, 1), -1, dtype=np.int64), np.zeros(1, dtype=np.int64)
_NO_MASK, _NO_RAW, _NO_2D = np.zeros((1, 1), dtype=bool), np.zeros((1, 1, 2)), np.zeros((1, 1))


def external_commands(cfg, st: State, v_cmd: np.ndarray, actions: Actions | None):
    """The desired velocities with ``actions``' velocities in (clipped to each group's
    ``v_max``), and the raw unicycle inputs ``(mask, inputs)`` or None."""
    if actions is None:
        return v_cmd, None
    N, P = st.n_prey, st.mode.shape[1]
    raw = None
    if actions.velocity is not None:
        v_max = np.where(np.arange(N + P) < N, cfg.prey.v_max, cfg.predators.v_max)[None, :]
        v_ext = clip_norm(np.asarray(actions.velocity, dtype=float), v_max)
        v_cmd = np.where(actions.mask[..., None], v_ext, v_cmd)
    if actions.inputs is not None:
        if cfg.sim.mode != "unicycle":
            raise ValueError("raw unicycle inputs need sim.mode = unicycle")
        raw = (np.ascontiguousarray(actions.mask, dtype=bool),
               np.ascontiguousarray(actions.inputs, dtype=float))
    return v_cmd, raw


def _threads() -> int:
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # pragma: no cover - not Linux
        return os.cpu_count() or 1


#: Threads the kernels run a batch on (episodes are independent; results do not depend
#: on it). Default: the cores this process may use.
THREADS = _threads()
_POOL: list = []


def _run(kernel, B, *args):
    """``kernel(b0, b1, *args)`` over the batch, in THREADS slices for large batches."""
    n = min(THREADS, B // PARALLEL_THRESHOLD) if B >= PARALLEL_THRESHOLD else 1
    if n <= 1:
        kernel(0, B, *args)
        return
    if not _POOL or _POOL[0]._max_workers < n:
        from concurrent.futures import ThreadPoolExecutor
        _POOL[:] = [ThreadPoolExecutor(max_workers=n)]
    cuts = np.linspace(0, B, n + 1).astype(int)
    futures = [_POOL[0].submit(kernel, int(cuts[i]), int(cuts[i + 1]), *args)
               for i in range(n)]
    for f in futures:
        f.result()


@njit(cache=True)
def _fill_ragged(rng, flat, off):
    for b in range(off.shape[0] - 1):
        streams.fill(rng, b, flat, off[b], off[b + 1] - off[b])


#: Skin [m] of the sparse backend's prey neighbour lists: the pairs within max(r_c, r) +
#: skin, of all prey, are listed once and filtered every step until some prey has moved
#: skin / 2 from where the list was made (Verlet lists; 0 turns them off). The pairs in
#: range, and so the results, are the same either way.
VERLET_SKIN = 1.0


def _sparse_structures(eng, b, use_cells, p, x, alive, escaped, xp):
    """``structures`` of episode ``b`` of a sparse engine, through its Verlet list."""
    if VERLET_SKIN <= 0:
        return structures(use_cells, neighbour_radius(p), p.prey_r_d, p.predators_r_sense, x,
                          alive, escaped, xp)
    lists = eng.__dict__.setdefault("_verlet", {})
    v = lists.get(b)
    if v is None or v[0].shape != x.shape or v[3] != VERLET_SKIN \
            or moved_far(x, v[0], VERLET_SKIN / 2):
        R, everyone = neighbour_radius(p) + VERLET_SKIN, np.ones(x.shape[0], dtype=bool)
        ptr, idx, _ = prey_pairs(use_cells, make_grid(use_cells, x, everyone, R), x, everyone, R)
        v = lists[b] = (x.copy(), ptr, idx, VERLET_SKIN)
    return structures_listed(use_cells, neighbour_radius(p), p.prey_r_d, p.predators_r_sense,
                             x, alive, escaped, xp, v[1], v[2])


def _draw(eng, sizes):
    """``sizes[b]`` normals from each episode's stream; the flat array and the offsets."""
    off = np.zeros(len(sizes) + 1, dtype=np.int64)
    off[1:] = np.cumsum(sizes)
    flat = np.empty(int(off[-1]))
    _fill_ragged(eng.streams, flat, off)
    return flat, off[:-1]


def _freeze(done, new: dict, old: State) -> None:
    """Finished episodes keep their rows: the kernels skip them."""
    if done.any():
        rows = np.flatnonzero(done)
        for name, a in new.items():
            a[rows] = getattr(old, name)[rows]


def _outputs(st: State, names, out: State | None) -> dict:
    """Arrays for the fields ``names`` of the next state: ``out``'s, or new ones."""
    if out is None:
        d = st.__dict__
        return {k: np.empty_like(d[k]) for k in names}
    d = out.__dict__
    return {k: d[k] for k in names}


def _result(st: State, moved: dict, memory: dict, out: State | None) -> State:
    if out is None:
        return State(n_prey=st.n_prey, home=st.home, **moved, **memory)
    if st.alarm_key is not None:  # a resized sparse alarm list
        out.alarm_pos, out.alarm_ttl = memory["alarm_pos"], memory["alarm_ttl"]
        out.alarm_key = memory["alarm_key"]
    out.home = st.home
    return out


def _decided(st, mem, v, alarm, old, count):
    """The arguments of _decide_one after the neighbour structures."""
    return (st.pos, st.vel, st.alive, st.escaped, st.t, st.w, st.vg, *old, st.mode,
            st.t_entered, st.c2, st.target, st.trap, st.wp, st.vw, st.xg, st.home, st.kills,
            st.rr, st.attacks, mem["w"], mem["vg"], *alarm, mem["mode"], mem["t_entered"],
            mem["c2"], mem["target"], mem["trap"], mem["wp"], mem["vw"], mem["xg"], mem["rr"],
            mem["attacks"], v, count)


def _dense_alarm(st, mem):
    """The (B, N, P) alarm memory seen as (B, N * P) entries, as the sparse list."""
    (B, N, P), ap, at = st.alarm_ttl.shape, mem["alarm_pos"], mem["alarm_ttl"]
    return ((ap.reshape(B, N * P, 2), at.reshape(B, N * P), _NO_KEY),
            (st.alarm_pos.reshape(B, N * P, 2), st.alarm_ttl.reshape(B, N * P), _NO_KEY))


def decide(eng, st, out=None):
    """``engine.decide`` of the compiled backends; returns an ``engine.Decision``.

    The behaviours' memory goes into ``out``'s arrays when given (see ``step``).
    """
    N, (B, P) = st.n_prey, st.mode.shape
    dense = eng.backend == "fast"
    use_cells = N > CELL_THRESHOLD
    p = eng._params
    mem = _outputs(st, _MEMORY[5:] + _MEMORY[:4 if dense else 2], out)
    v = np.zeros((B, N + P, 2))
    if dense:
        alarm, old = _dense_alarm(st, mem)
        _run(_decide_range, B, use_cells, p, eng.streams, N, P, st.done,
             *_decided(st, mem, v, alarm, old, _NO_COUNT))
        _freeze(st.done, mem, st)
        return Decision(mem, v, st.alive & ~st.escaped)
    # the neighbour lists first: they fix how many normals each episode draws
    structs, sizes, bound = [None] * B, np.zeros(B, dtype=np.int64), np.zeros(B, np.int64)
    for b in np.flatnonzero(~st.done):
        S = _sparse_structures(eng, b, use_cells, p, st.pos[b, :N], st.alive[b],
                               st.escaped[b], st.pos[b, N:])
        ptr, sidx, sflag = S[0], S[4], S[5]
        structs[b] = S
        sizes[b] = 2 * N + 4 * P + 2 * S[6] + 2 * int(np.count_nonzero(sflag & 1))
        # k hears p only through a neighbour l that detects p
        bound[b] = int(np.diff(ptr)[sidx[(sflag & 2) > 0]].sum())
    flat, noff = _draw(eng, sizes)
    n_old = (st.alarm_key >= 0).sum(axis=1)
    cap = max(int((n_old + bound).max()), 1)
    alarm = (np.zeros((B, cap, 2)), np.zeros((B, cap)), np.full((B, cap), -1, dtype=np.int64))
    keep = min(cap, st.alarm_key.shape[1])  # done episodes keep their memory
    for a, o in zip(alarm, (st.alarm_pos, st.alarm_ttl, st.alarm_key)):
        a[:, :keep] = o[:, :keep]
    count = np.zeros(B, dtype=np.int64)
    arrays = _decided(st, mem, v, alarm, (st.alarm_pos, st.alarm_ttl, st.alarm_key), count)
    for b in np.flatnonzero(~st.done):
        _decide_with(int(b), p, flat, noff, N, P, *structs[b], *arrays)
    _freeze(st.done, mem, st)
    n = max(int(count.max()), int((st.alarm_key[st.done] >= 0).sum(axis=1).max(initial=0)), 1)
    for k, a in zip(("alarm_pos", "alarm_ttl", "alarm_key"), alarm):
        mem[k] = np.ascontiguousarray(a[:, :n])
    return Decision(mem, v, st.alive & ~st.escaped)


def advance(eng, st, dec, actions=None, out=None):
    """``engine.advance`` of the compiled backends (into ``out``'s arrays when given)."""
    cfg = eng.cfg
    sim = cfg.sim
    N, (B, P) = st.n_prey, st.mode.shape
    p = eng._params
    v_cmd, raw = external_commands(cfg, st, dec.v_cmd, actions)  # dead prey: 0 (decide)
    raw_mask, raw_u, has_raw = (_NO_MASK, _NO_RAW, False) if raw is None else (*raw, True)
    if actions is not None:
        movable = np.concatenate([st.alive, np.ones((B, P), dtype=bool)], axis=1)
        v_cmd = np.where(movable[..., None], v_cmd, 0.0)
    unicycle = sim.mode == "unicycle"
    turn = _NO_MASK
    if unicycle:  # numpy's hypot and arctan2, as control.reference_from_velocity
        v_d = np.hypot(v_cmd[..., 0], v_cmd[..., 1])
        head = np.arctan2(v_cmd[..., 1], v_cmd[..., 0])
    else:
        v_d = head = _NO_2D
        turn = np.zeros(st.theta.shape, dtype=bool)
    o = _outputs(st, _MOVED, out)
    _run(_advance_range, B, unicycle, N > CELL_THRESHOLD, p, N, P, st.done,
         *_moved(st, dec.active, v_cmd, v_d, head, raw_mask, raw_u, has_raw, o, turn))
    _finish(st, o, turn, unicycle)
    return _result(st, o, dec.memory, out)


def _moved(st, active, v_cmd, v_d, head, raw_mask, raw_u, has_raw, o, turn):
    """The arguments of _advance_one after the sizes."""
    return (st.pos, st.theta, st.theta_d, st.alive, st.escaped, active, v_cmd, v_d, head,
            raw_mask, raw_u, has_raw, st.home, st.track_sq, st.track_n, st.kill_time,
            st.killer, st.escape_time, st.steps, *o.values(), turn)


def _finish(st, fields, turn, unicycle):
    """After the kernels: the point-mass headings, and the finished rows of ``fields``."""
    if not unicycle:  # heading of the velocity, numpy's arctan2 (engine._move_point_mass)
        vc = fields["vel_cmd"]
        np.copyto(fields["theta"], np.arctan2(vc[..., 1], vc[..., 0]), where=turn)
    _freeze(st.done, fields, st)
    if not unicycle:
        np.copyto(fields["theta_d"], fields["theta"])


#: The fields of a packed state by buffer, in the order of _unpack.
PACKED = (
    (np.float64, ("t", "pos", "theta", "vel", "vel_cmd", "theta_d", "err_pos", "err_head",
                  "track_sq", "track_n", "kill_time", "escape_time", "w", "vg", "alarm_pos",
                  "alarm_ttl", "t_entered", "c2", "wp", "vw", "xg", "home")),
    (np.int64, ("steps", "rr", "attacks", "killer", "target", "trap", "kills")),
    (np.bool_, ("done", "alive", "escaped")),
    (np.int8, ("end_reason", "mode")))


def pack(st: State) -> tuple[tuple, State]:
    """A copy of a dense state whose fields are views of one buffer per dtype, and
    ``(buffers, fields)``: ``step_packed`` hands a kernel the buffers, not 77 arrays."""
    bufs, views = [], {}
    for dtype, names in PACKED:
        arrays = [getattr(st, k) for k in names]
        buf = np.empty(sum(a.size for a in arrays), dtype=dtype)
        o = 0
        for k, a in zip(names, arrays):
            views[k] = buf[o:o + a.size].reshape(a.shape)
            views[k][...] = a
            o += a.size
        bufs.append(buf)
    return (tuple(bufs), views), State(n_prey=st.n_prey, **views)


def step_packed(eng, st: State, out: State, packed: tuple, out_packed: tuple) -> State:
    """A point-mass ``step`` of the fast backend from the packed ``st`` into the packed
    ``out`` (``pack``'s; their fields not reassigned since)."""
    N, (B, P) = st.n_prey, st.mode.shape
    p = eng._params
    turn = _scratch(eng, st)
    _run(_step_packed, B, N > CELL_THRESHOLD, p, eng.streams, B, N, P, *packed[0],
         *out_packed[0], turn)
    _finish(st, out_packed[1], turn, False)
    return out


def _scratch(eng, st):
    """The engine's (B, M) bool work array (its running rows rewritten every step)."""
    s = getattr(eng, "_work", None)
    if s is None or s.shape != st.theta.shape:
        s = eng._work = np.empty(st.theta.shape, dtype=bool)
    return s


def step(eng, st, actions=None, out=None):
    """``engine.step`` of the compiled backends."""
    if eng.backend == "sparse" or actions is not None or eng.cfg.sim.mode == "unicycle":
        return advance(eng, st, decide(eng, st, out), actions, out)
    # point-mass, dense: one kernel call for the whole step
    N, (B, P) = st.n_prey, st.mode.shape
    p = eng._params
    mem = _outputs(st, _MEMORY[5:] + _MEMORY[:4], out)
    o = _outputs(st, _MOVED, out)
    alarm, old = _dense_alarm(st, mem)
    turn = _scratch(eng, st)
    _run(_step_range, B, N > CELL_THRESHOLD, p, eng.streams, N, P, st.done,
         *_decided(st, mem, o["vel_cmd"], alarm, old, _NO_COUNT), st.theta, st.theta_d,
         st.track_sq, st.track_n, st.kill_time, st.killer, st.escape_time, st.steps,
         *o.values(), turn)
    _freeze(st.done, mem, st)
    _finish(st, o, turn, False)
    return _result(st, o, mem, out)


@njit(cache=True)
def init_estimates(dense, food_x, food_y, sqrt_kappa, r_sense, sigma_g, x, xp, noise, noff,
                   fallback, w, xg):
    """The first estimates of a batch (MODEL.md §4.2, §5.2): each prey's first food
    measurement, each predator's mean of the noisy positions of the prey it sees
    (``fallback``, the school's centre, if none). ``dense``: the noise of every
    predator-prey pair is drawn; else only that of the pairs in sight, in order."""
    B, N, P = x.shape[0], x.shape[1], xp.shape[1]
    for b in range(B):
        o = noff[b]
        for k in range(N):
            w[b, k, 0], w[b, k, 1] = estimation.noisy_food(
                food_x, food_y, x[b, k, 0], x[b, k, 1], sqrt_kappa, noise[o + 2 * k],
                noise[o + 2 * k + 1])
        m = o + 2 * N
        for q in range(P):
            s0, s1, cnt = 0.0, 0.0, 0
            for n in range(N):
                dx, dy = xp[b, q, 0] - x[b, n, 0], xp[b, q, 1] - x[b, n, 1]
                j = o + 2 * N + 2 * (q * N + n) if dense else m
                if math.sqrt(dx * dx + dy * dy) <= r_sense:
                    s0 += x[b, n, 0] + sigma_g * noise[j]
                    s1 += x[b, n, 1] + sigma_g * noise[j + 1]
                    m += 2
                    cnt += 1
            if cnt > 0:
                xg[b, q, 0], xg[b, q, 1] = s0 / cnt, s1 / cnt
            else:
                xg[b, q, 0], xg[b, q, 1] = fallback[b, 0], fallback[b, 1]


@njit(cache=True)
def count_seen(x, xp, r_sense, out):
    """The predator-prey pairs in sight in each episode."""
    B, N, P = x.shape[0], x.shape[1], xp.shape[1]
    for b in range(B):
        c = 0
        for q in range(P):
            for n in range(N):
                dx, dy = xp[b, q, 0] - x[b, n, 0], xp[b, q, 1] - x[b, n, 1]
                if math.sqrt(dx * dx + dy * dy) <= r_sense:
                    c += 1
        out[b] = c
