"""The batch: the kernels over a batch's episodes, threads, noise, packed states.

The engine's machinery around :mod:`.kernel`: each episode of a batch is stepped by
``decide_episode`` and ``advance_episode`` with its own noise stream, on ``THREADS``
threads for large batches; finished episodes are skipped and keep their rows. The
``sparse`` backend finds each episode's neighbours through Verlet lists kept here, and
draws noise only for the pairs in range.
"""

from __future__ import annotations

import os

import numpy as np
from numba import njit

from ..models import estimation
from . import streams
from ..models.vec import clip, norm
from .kernel import (advance_episode, decide_episode, held_room, history, neighbour_radius,
                     noise_size, occludes, strategy_noise)
from .neighbours import make_grid, moved_far, prey_pairs, structures, structures_listed
from .params import option
from .state import Actions, Decision, State

#: Prey counts from which neighbours are found with cell lists rather than all pairs.
#: Either way the neighbour lists are the same, sorted by index: only the cost differs.
CELL_THRESHOLD = 64
#: Episodes per thread below which a batch runs on one thread.
PARALLEL_THRESHOLD = 8
_UNICYCLE = option("sim.mode", "unicycle")


@njit(cache=True)
def _decide_one(b, prm, world, rng, noise, N, P, ptr, idx, pd_, sptr, sidx, sflag, n_det,
                arrays):
    # draw the step's normals of episode b from its stream, then decide. The kernels
    # take the parameters as an array of one record: numba types a record argument
    # slowly (6 us a call), an array at once
    n = noise_size(prm[0], N, P, sflag, idx.shape[0]) + strategy_noise(prm[0], N)
    if n > noise.shape[0]:
        noise = np.empty(n)
    streams.fill(rng, b, noise, 0, n)
    decide_episode(b, prm[0], world, noise, N, P, ptr, idx, pd_, sptr, sidx, sflag, n_det,
                   arrays)


@njit(cache=True, nogil=True)
def _decide_range(b0, b1, use_cells, prm, world, rng, N, P, done, arrays):
    # all pairs or cell lists, found afresh every step
    p = prm[0]
    pos, alive, escaped = arrays[0], arrays[2], arrays[3]
    noise = np.empty(2 * N + 4 * P + 4 * N * P + 2 + strategy_noise(p, N))
    occl = occludes(p, world)
    for b in range(b0, b1):
        if not done[b]:
            ptr, idx, pd_, sptr, sidx, sflag, n_det = structures(
                use_cells, neighbour_radius(p), p.prey_r_d, p.predators_r_sense, pos[b, :N],
                alive[b], escaped[b], pos[b, N:], world, occl)
            n = noise_size(p, N, P, sflag, idx.shape[0]) + strategy_noise(p, N)
            if n > noise.shape[0]:  # the links draw by list entry
                noise = np.empty(n)
            streams.fill(rng, b, noise, 0, n)
            decide_episode(b, p, world, noise, N, P, ptr, idx, pd_, sptr, sidx, sflag, n_det,
                           arrays)


@njit(cache=True, nogil=True)
def _advance_range(b0, b1, unicycle, use_cells, prm, world, N, P, done, arrays):
    for b in range(b0, b1):
        if not done[b]:
            advance_episode(b, unicycle, use_cells, prm[0], world, N, P, arrays)


@njit(cache=True, nogil=True)
def _step_range(b0, b1, unicycle, use_cells, prm, world, rng, N, P, done, dec, rest):
    # decide then advance in one call (no actions). dec: _decided(...); rest: the
    # placeholders of the raw inputs (_NO_RAW), then advance_episode's arrays that dec
    # does not hold (see step). The flags come from Python, not as constants, so that
    # _advance_range has the types of a call of its own (warm.py)
    pos, alive, escaped, home, food, v = dec[0], dec[2], dec[3], dec[18], dec[48], dec[55]
    _decide_range(b0, b1, use_cells, prm, world, rng, N, P, done, dec)
    active = np.empty(alive.shape, dtype=np.bool_)
    for b in range(b0, b1):
        for k in range(N):
            active[b, k] = alive[b, k] and not escaped[b, k]
    _advance_range(b0, b1, unicycle, use_cells, prm, world, N, P, done,
                   (pos, rest[3], rest[4], alive, escaped, active, v, rest[0], rest[1], rest[2],
                    home, food) + rest[5:])


# --- packed states: each field a view of one buffer per dtype (engine.Runner) ------

@njit(cache=True)
def _cut(buf, o, shape):
    # the next field of a buffer: a view of ``shape`` at offset o, and the next offset
    n = 1
    for d in shape:
        n *= d
    return buf[o:o + n].reshape(shape), o + n

@njit(cache=True)
def _unpack(f, i, c, s, B, N, P, H):
    """The fields of a packed state (PACKED order), as views of its buffers (the alarm
    list at the fast backend's capacity, N * P entries; H steps of messages)."""
    M = N + P
    t, o = _cut(f, 0, (B,))
    pos, o = _cut(f, o, (B, M, 2))
    theta, o = _cut(f, o, (B, M))
    vel, o = _cut(f, o, (B, M, 2))
    vel_cmd, o = _cut(f, o, (B, M, 2))
    ref, o = _cut(f, o, (B, M, 4))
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
    vs, o = _cut(f, o, (B, P, 2))
    xm, o = _cut(f, o, (B, N, 2))
    food, o = _cut(f, o, (B, 2))
    detour, o = _cut(f, o, (B, M))
    msg, o = _cut(f, o, (B, H, M, 4))
    heard, o = _cut(f, o, (B, P, P, 2))
    held, o = _cut(f, o, (B, held_room(N, P), 4))
    steps, o = _cut(i, 0, (B,))
    rr, o = _cut(i, o, (B,))
    attacks, o = _cut(i, o, (B,))
    killer, o = _cut(i, o, (B, N))
    target, o = _cut(i, o, (B, P))
    trap, o = _cut(i, o, (B, P))
    kills, o = _cut(i, o, (B, P))
    alarm_key, o = _cut(i, o, (B, N * P))
    held_key, o = _cut(i, o, (B, held_room(N, P)))
    done, o = _cut(c, 0, (B,))
    alive, o = _cut(c, o, (B, N))
    escaped, o = _cut(c, o, (B, N))
    bad, o = _cut(c, o, (B, M))
    end_reason, o = _cut(s, 0, (B,))
    mode, o = _cut(s, o, (B, P))
    return (t, pos, theta, vel, vel_cmd, ref, err_pos, err_head, track_sq, track_n,
            kill_time, escape_time, w, vg, alarm_pos, alarm_ttl, t_entered, c2, wp, vw,
            xg, home, vs, xm, food, detour, msg, heard, held, steps, rr, attacks, killer,
            target, trap, kills, alarm_key, held_key, done, alive, escaped, bad, end_reason,
            mode)

@njit(cache=True, nogil=True)
def _step_packed(b0, b1, prm, world, rng, fa, ia, ca, sa, fb, ib, cb, sb, count):
    # _step_range on packed states: eight buffers through the dispatcher, not 77 arrays.
    # The dispatcher types each argument of every call (about 0.3 us each, a tuple some
    # us): the sizes and flags come from the parameters and the shapes instead
    p = prm[0]
    B, N, P, H = rng.shape[0], p.prey_count, p.predators_count, history(p)
    use_cells = N > CELL_THRESHOLD
    unicycle = p.sim_mode == _UNICYCLE
    raw_mask, raw_u = np.zeros((1, 1), dtype=np.bool_), np.zeros((1, 1, 2))
    has_raw = raw_mask[0, 0]  # False, as a value: _advance_range keeps its one signature
    (t, pos, theta, vel, vel_cmd, ref, err_pos, err_head, track_sq, track_n,
     kill_time, escape_time, w, vg, alarm_pos, alarm_ttl, t_entered, c2, wp, vw, xg,
     home, vs, xm, food, detour, msg, heard, held, steps, rr, attacks, killer, target, trap,
     kills, alarm_key, held_key, done, alive, escaped, bad, end_reason, mode) = _unpack(
        fa, ia, ca, sa, B, N, P, H)
    (o_t, o_pos, o_theta, o_vel, o_vel_cmd, o_ref, o_err_pos, o_err_head, o_track_sq,
     o_track_n, o_kill_time, o_escape_time, o_w, o_vg, o_alarm_pos, o_alarm_ttl,
     o_t_entered, o_c2, o_wp, o_vw, o_xg, o_home, o_vs, o_xm, o_food, o_detour, o_msg,
     o_heard, o_held, o_steps, o_rr, o_attacks, o_killer, o_target, o_trap, o_kills,
     o_alarm_key, o_held_key, o_done, o_alive, o_escaped, o_bad, o_end_reason,
     o_mode) = _unpack(fb, ib, cb, sb, B, N, P, H)
    _step_range(b0, b1, unicycle, use_cells, prm, world, rng, N, P, done,
                (pos, vel, alive, escaped, t, w, vg, alarm_pos, alarm_ttl, alarm_key, mode,
                 t_entered, c2, target, trap, wp, vw, xg, home, kills, rr, attacks, vs, xm,
                 food, detour, msg, bad, heard, held_key, held, o_w, o_vg, o_alarm_pos,
                 o_alarm_ttl, o_alarm_key, o_mode, o_t_entered, o_c2, o_target, o_trap, o_wp,
                 o_vw, o_xg, o_rr, o_attacks, o_vs, o_xm, o_food, o_detour, o_msg, o_bad,
                 o_heard, o_held_key, o_held, o_vel_cmd, count),
                (raw_mask, raw_u, has_raw, theta, ref, track_sq, track_n, kill_time,
                 killer, escape_time, steps, o_pos, o_theta, o_ref, o_err_pos,
                 o_err_head, o_track_sq, o_track_n, o_alive, o_escaped, o_kill_time,
                 o_killer, o_escape_time, o_kills, o_end_reason, o_done, o_t, o_steps,
                 o_vel, o_vel_cmd))


# --- Python side ------------------------------------------------------------------------

# the behaviours' State fields, in the order of decide_episode's outputs
_MEMORY = ("w", "vg", "alarm_pos", "alarm_ttl", "alarm_key", "mode", "t_entered", "c2",
           "target", "trap", "wp", "vw", "xg", "rr", "attacks", "vs", "xm", "food", "detour",
           "msg", "bad", "heard", "held_key", "held")
# the lists of the sparse backend, grown as a step needs (keys first), and their fields
LISTS = (("alarm_key", "alarm_pos", "alarm_ttl"), ("held_key", "held"))
LISTED = sum(LISTS, ())
# the State fields advance writes, in the order of advance_episode's outputs
_MOVED = ("pos", "theta", "ref", "err_pos", "err_head", "track_sq", "track_n", "alive",
          "escaped", "kill_time", "killer", "escape_time", "kills", "end_reason", "done", "t",
          "steps", "vel", "vel_cmd")
# placeholders for the raw unicycle inputs when there are none: mask, inputs, flag
_NO_RAW = (np.zeros((1, 1), dtype=bool), np.zeros((1, 1, 2)), False)


def external_commands(cfg, st: State, v_cmd: np.ndarray, actions: Actions | None):
    """The desired velocities with ``actions``' velocities in (clipped to each group's
    ``v_max``), and the raw unicycle inputs ``(mask, inputs)`` or None."""
    if actions is None:
        return v_cmd, None
    N, P = st.n_prey, st.mode.shape[1]
    raw = None
    if actions.velocity is not None:
        v_ext = np.ascontiguousarray(actions.velocity, dtype=float)
        v_cmd = _clipped(v_ext, actions.mask, v_cmd, N, cfg.prey.v_max, cfg.predators.v_max)
    if actions.inputs is not None:
        if cfg.sim.mode != "unicycle":
            raise ValueError("raw unicycle inputs need sim.mode = unicycle")
        raw = (np.ascontiguousarray(actions.mask, dtype=bool),
               np.ascontiguousarray(actions.inputs, dtype=float))
    return v_cmd, raw


@njit(cache=True)
def _clipped(v_ext, mask, v_cmd, N, v_prey, v_pred):
    # v_cmd with the masked vehicles' external velocities in, held to their group's v_max
    out = v_cmd.copy()
    for b in range(v_ext.shape[0]):
        for i in range(v_ext.shape[1]):
            if mask[b, i]:
                out[b, i, 0], out[b, i, 1] = clip(v_ext[b, i, 0], v_ext[b, i, 1],
                                                  v_prey if i < N else v_pred)
    return out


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


#: Skin [m] of the sparse backend's prey neighbour lists: the pairs within max(r_c, r) +
#: skin, of all prey, are listed once and filtered every step until some prey has moved
#: skin / 2 from where the list was made (Verlet lists; 0 turns them off). The pairs in
#: range, and so the results, are the same either way.
VERLET_SKIN = 1.0


def _sparse_structures(eng, b, use_cells, x, alive, escaped, xp):
    """``structures`` of episode ``b`` of a sparse engine, through its Verlet list."""
    p = eng._params
    R = neighbour_radius.py_func(p)
    world, occl = eng._world, occludes.py_func(p, eng._world)
    if VERLET_SKIN <= 0:
        return structures(use_cells, R, p.prey_r_d, p.predators_r_sense, x, alive, escaped, xp,
                          world, occl)
    lists = eng.__dict__.setdefault("_verlet", {})
    v = lists.get(b)
    if v is None or v[0].shape != x.shape or v[3] != VERLET_SKIN \
            or moved_far(x, v[0], VERLET_SKIN / 2):
        everyone = np.ones(x.shape[0], dtype=bool)
        ptr, idx, _ = prey_pairs(use_cells, make_grid(use_cells, x, everyone, R + VERLET_SKIN),
                                 x, everyone, R + VERLET_SKIN)
        v = lists[b] = (x.copy(), ptr, idx, VERLET_SKIN)
    return structures_listed(use_cells, R, p.prey_r_d, p.predators_r_sense, x, alive, escaped,
                             xp, v[1], v[2], world, occl)


def _freeze(done, new: dict, old: State) -> None:
    """Finished episodes keep their rows: the kernels skip them."""
    if done.any():
        rows = np.flatnonzero(done)
        for name, a in new.items():
            a[rows] = getattr(old, name)[rows]


def _room(st: State, names, cap: int) -> dict:
    """Arrays for the list fields ``names`` (keys first) with room for ``cap`` entries;
    finished episodes keep their rows (the kernels skip them)."""
    out = {}
    for k in names:
        a = getattr(st, k)
        out[k] = np.full((a.shape[0], cap) + a.shape[2:], -1 if k == names[0] else 0,
                         dtype=a.dtype)
        keep = min(cap, a.shape[1])
        out[k][:, :keep] = a[:, :keep]
    return out


def _outputs(st: State, names, out: State | None) -> dict:
    """Arrays for the fields ``names`` of the next state: ``out``'s, or new ones."""
    d = st.__dict__ if out is None else out.__dict__
    return {k: np.empty_like(d[k]) if out is None else d[k] for k in names}


def _result(st: State, moved: dict, memory: dict, out: State | None) -> State:
    if out is None:
        return State(n_prey=st.n_prey, home=st.home, **moved, **memory)
    for k in LISTED:  # a sparse list may have grown
        setattr(out, k, memory[k])
    out.home = st.home
    return out


def _decided(st, mem, v, count):
    """The arguments of decide_episode after the neighbour structures."""
    return (st.pos, st.vel, st.alive, st.escaped, st.t, st.w, st.vg, st.alarm_pos,
            st.alarm_ttl, st.alarm_key, st.mode, st.t_entered, st.c2, st.target, st.trap,
            st.wp, st.vw, st.xg, st.home, st.kills, st.rr, st.attacks, st.vs, st.xm, st.food,
            st.detour, st.msg, st.bad, st.heard, st.held_key, st.held,
            *(mem[k] for k in _MEMORY), v, count)


def decide(eng, st, out=None):
    """``engine.decide``; returns an ``engine.Decision``.

    The behaviours' memory goes into ``out``'s arrays when given (see ``step``).
    """
    N, (B, P) = st.n_prey, st.mode.shape
    use_cells = N > CELL_THRESHOLD
    p = eng._prm
    v = np.zeros((B, N + P, 2))
    count = np.zeros(B, dtype=np.int64)
    if eng.backend == "fast":
        mem = _outputs(st, _MEMORY, out)
        _run(_decide_range, B, use_cells, p, eng._world, eng.streams, N, P, st.done,
             _decided(st, mem, v, count))
        _freeze(st.done, mem, st)
        return Decision(mem, v, st.alive & ~st.escaped)
    # sparse: the lists get the room the step can fill, bound by the sensing lists
    mem = _outputs(st, [k for k in _MEMORY if k not in LISTED], out)
    structs = [None] * B
    room = np.array([(getattr(st, names[0]) >= 0).sum(axis=1) for names in LISTS])
    for b in np.flatnonzero(~st.done):
        S = _sparse_structures(eng, b, use_cells, st.pos[b, :N], st.alive[b], st.escaped[b],
                               st.pos[b, N:])
        ptr, sidx, sflag = S[0], S[4], S[5]
        structs[b] = S
        # k hears p only through a neighbour l that detects p
        room[0, b] += np.diff(ptr)[sidx[(sflag & 2) > 0]].sum()
        # the food, the nodes of interest, one per sighting and one per detection
        room[1, b] = N + P + ((sflag & 1) > 0).sum() + ((sflag & 2) > 0).sum()
    lists = {}
    for names, cap in zip(LISTS, room):
        lists.update(_room(st, names, max(int(cap.max()), 1)))
    arrays = _decided(st, {**mem, **lists}, v, count)
    for b in np.flatnonzero(~st.done):
        S = structs[b]  # at most two normals per flag of the sensing lists
        noise = np.empty(2 * N + 4 * P + 4 * len(S[4]) + 2 + N)  # grown for the links
        _decide_one(int(b), p, eng._world, eng.streams, noise, N, P, *S, arrays)
    _freeze(st.done, mem, st)
    for names in LISTS:
        n = max(int((lists[names[0]] >= 0).sum(axis=1).max()), 1)
        mem.update({k: np.ascontiguousarray(lists[k][:, :n]) for k in names})
    return Decision(mem, v, st.alive & ~st.escaped)


def advance(eng, st, dec, actions=None, out=None):
    """``engine.advance`` (into ``out``'s arrays when given)."""
    cfg = eng.cfg
    N, (B, P) = st.n_prey, st.mode.shape
    v_cmd, raw = external_commands(cfg, st, dec.v_cmd, actions)  # dead prey: 0 (decide)
    raw_mask, raw_u, has_raw = _NO_RAW if raw is None else (*raw, True)
    if actions is not None:
        movable = np.concatenate([st.alive, np.ones((B, P), dtype=bool)], axis=1)
        v_cmd = np.where(movable[..., None], v_cmd, 0.0)
    o = _outputs(st, _MOVED, out)
    _run(_advance_range, B, cfg.sim.mode == "unicycle", N > CELL_THRESHOLD, eng._prm,
         eng._world, N, P, st.done,
         (st.pos, st.theta, st.ref, st.alive, st.escaped, dec.active, v_cmd, raw_mask, raw_u,
          has_raw, st.home, dec.memory["food"], st.track_sq, st.track_n, st.kill_time,
          st.killer, st.escape_time, st.steps, *o.values()))
    _freeze(st.done, o, st)
    return _result(st, o, dec.memory, out)


#: The fields of a packed state by buffer, in the order of _unpack.
PACKED = (
    (np.float64, ("t", "pos", "theta", "vel", "vel_cmd", "ref", "err_pos", "err_head",
                  "track_sq", "track_n", "kill_time", "escape_time", "w", "vg", "alarm_pos",
                  "alarm_ttl", "t_entered", "c2", "wp", "vw", "xg", "home", "vs", "xm", "food",
                  "detour", "msg", "heard", "held")),
    (np.int64, ("steps", "rr", "attacks", "killer", "target", "trap", "kills", "alarm_key",
                "held_key")),
    (np.bool_, ("done", "alive", "escaped", "bad")),
    (np.int8, ("end_reason", "mode")))


def pack(st: State) -> tuple[tuple, State]:
    """A copy of a fast backend's state whose fields are views of one buffer per dtype,
    and ``(buffers, fields)``: ``step_packed`` hands a kernel the buffers, not 77 arrays."""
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


def packed_args(eng, st: State, packed: tuple, out_packed: tuple,
                count: np.ndarray) -> tuple:
    """The arguments of a point-mass step of the fast backend from the packed ``st`` into
    the packed ``out`` (``pack``'s; their fields not reassigned since), made once: a
    runner then steps with ``step_packed(args, st, out_fields)``. ``count`` (B,) int64
    is scratch."""
    return (st.batch, eng._prm, eng._world, eng.streams, *packed[0], *out_packed[0], count)


def step_packed(args: tuple, st: State, out_fields: dict) -> None:
    """A step with ``packed_args``'s arguments; finished rows of ``st`` kept."""
    _run(_step_packed, *args)
    _freeze(st.done, out_fields, st)


def step(eng, st, actions=None, out=None):
    """``engine.step``."""
    if eng.backend == "sparse" or actions is not None or eng.cfg.sim.mode == "unicycle":
        return advance(eng, st, decide(eng, st, out), actions, out)
    # point-mass, fast: one kernel call for the whole step
    N, (B, P) = st.n_prey, st.mode.shape
    mem = _outputs(st, _MEMORY, out)
    o = _outputs(st, _MOVED, out)
    _run(_step_range, B, False, N > CELL_THRESHOLD, eng._prm, eng._world, eng.streams, N, P,
         st.done,
         _decided(st, mem, o["vel_cmd"], np.zeros(B, dtype=np.int64)),
         _NO_RAW + (st.theta, st.ref, st.track_sq, st.track_n, st.kill_time, st.killer,
          st.escape_time, st.steps, *o.values()))
    _freeze(st.done, mem, st)
    _freeze(st.done, o, st)
    return _result(st, o, mem, out)


@njit(cache=True)
def init_estimates(rng, food_x, food_y, sqrt_kappa, r_sense, sigma_g, x, xp, fallback, w, xg):
    """The first estimates of a batch (MODEL.md §4.2, §5.2), drawn from each episode's
    stream: each prey's first food measurement, each predator's mean of the noisy
    positions of the prey it sees (``fallback``, the school's centre, if none); two
    normals per prey, then two per predator-prey pair in sight, in order."""
    B, N, P = x.shape[0], x.shape[1], xp.shape[1]
    for b in range(B):
        seen = 0
        for q in range(P):
            for n in range(N):
                seen += norm(xp[b, q, 0] - x[b, n, 0], xp[b, q, 1] - x[b, n, 1]) <= r_sense
        noise = np.empty(2 * N + 2 * seen)
        streams.fill(rng, b, noise, 0, noise.shape[0])
        for k in range(N):
            w[b, k, 0], w[b, k, 1] = estimation.noisy_food(
                food_x, food_y, x[b, k, 0], x[b, k, 1], sqrt_kappa, noise[2 * k],
                noise[2 * k + 1])
        m = 2 * N
        for q in range(P):
            s0, s1, cnt = 0.0, 0.0, 0
            for n in range(N):
                if norm(xp[b, q, 0] - x[b, n, 0], xp[b, q, 1] - x[b, n, 1]) <= r_sense:
                    s0 += x[b, n, 0] + sigma_g * noise[m]
                    s1 += x[b, n, 1] + sigma_g * noise[m + 1]
                    m += 2
                    cnt += 1
            if cnt > 0:
                xg[b, q, 0], xg[b, q, 1] = s0 / cnt, s1 / cnt
            else:
                xg[b, q, 0], xg[b, q, 1] = fallback[b, 0], fallback[b, 1]
