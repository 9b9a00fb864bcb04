"""The batch: the kernel over a batch's episodes, threads, noise, packed states.

The engine's machinery around :mod:`.kernel`, one compiled entry point per backend:
:func:`_fast` steps a range of episodes from one packed state into another (the fields
views of one buffer per dtype, :mod:`.layout`), finding every neighbour afresh; on
``THREADS`` threads for large batches. :func:`_sparse` steps one episode whose neighbour
lists come from the Verlet lists kept here, its alarm and held-noise lists grown to the
room the step can fill. Each episode draws its noise from its own stream; finished
episodes are skipped and keep their rows. Either entry decides, advances, or both
(``engine.decide``, ``engine.advance``, ``engine.step``).
"""

from __future__ import annotations

import os
from typing import NamedTuple

import numpy as np
from numba import njit

from ..models import estimation
from ..models.dynamics import command_max
from ..models.events import in_play
from ..models.sensing import sees
from ..models.planar import clip_command, norm
from . import layout, streams
from .kernel import (Commands, Lists, advance_episode, decide_episode, draws, history,
                     neighbour_radius, occludes)
from .layout import LISTED, LISTS
from .neighbours import make_grid, moved_far, prey_pairs, structures, structures_listed
from .state import Actions, Decision, State

#: Prey counts from which neighbours are found with cell lists rather than all pairs.
#: Either way the neighbour lists are the same, sorted by index: only the cost differs.
CELL_THRESHOLD = 64
#: Episodes per thread below which a batch runs on one thread.
PARALLEL_THRESHOLD = 8


@njit(cache=True)
def _noise_buffer(p, N, P):
    # room for the step's normals of the paper's scenario (draws grows it for the links)
    return np.empty(2 * N + 4 * P + 4 * N * P + 2 + N)


@njit(cache=True, nogil=True)
def _fast(b0, b1, decide, advance, unicycle, use_cells, prm, world, rng, N, P, old_bufs,
          new_bufs, msg, bad, v, raw_mask, u, has_raw):
    """Episodes ``b0:b1`` of a packed state (``old_bufs``, and the message ring ``msg,
    bad``, written in place) one step on: decided, advanced, or both, into ``new_bufs``;
    the commands ``v, raw_mask, u, has_raw`` (:data:`~.kernel.Commands`). The parameters
    come as an array of one record: numba types a record argument slowly (6 us a call),
    an array at once; the ring and the commands come as arrays, since the dispatcher
    types a namedtuple argument in Python, some microseconds a call."""
    p, messages, cmd = prm[0], layout.Messages(msg, bad), Commands(v, raw_mask, u, has_raw)
    B = bad.shape[0]
    old = layout.unpack(old_bufs, messages, B, N, P, history(p))
    new = layout.unpack(new_bufs, messages, B, N, P, history(p))
    buf = _noise_buffer(p, N, P) if decide else np.empty(0)
    occl = occludes(p, world)
    pos, sch = old.vehicles.pos, old.school
    for b in range(b0, b1):
        if old.clock.done[b]:
            continue
        if decide:
            lists = Lists(*structures(use_cells, neighbour_radius(p), p.prey_r_d,
                                      p.predators_r_sense, pos[b, :N], sch.alive[b],
                                      sch.escaped[b], pos[b, N:], world, occl))
            noise = draws(p, N, P, lists, buf)
            buf = noise.buf
            streams.fill(rng, b, buf, 0, noise.size)
            decide_episode(b, p, world, N, P, old, new, lists, noise)
        if advance:
            advance_episode(b, p, world, N, P, unicycle, use_cells, old, new, cmd)


@njit(cache=True)
def _sparse(b, decide, advance, unicycle, use_cells, prm, world, rng, old, new, lists, cmd):
    """Episode ``b`` one step on (see :func:`_fast`), its neighbour lists given, the
    state as groups (:func:`.layout.groups`)."""
    p = prm[0]
    N, P = old.school.alive.shape[1], old.pod.mode.shape[1]
    if decide:
        noise = draws(p, N, P, lists, _noise_buffer(p, N, P))
        streams.fill(rng, b, noise.buf, 0, noise.size)
        decide_episode(b, p, world, N, P, old, new, lists, noise)
    if advance:
        advance_episode(b, p, world, N, P, unicycle, use_cells, old, new, cmd)


# --- Python side ------------------------------------------------------------------------

# the fields a step writes (the rest, home, stays)
_WRITTEN = layout.DECIDED + layout.ADVANCED
# placeholders for the raw unicycle inputs when there are none: mask, inputs, flag
_NO_RAW = (np.zeros((1, 1), dtype=bool), np.zeros((1, 1, 2)), False)
# an advance's neighbour lists (none: it finds its own), by type
_NO_LISTS = Lists(np.zeros(1, dtype=np.int64), np.zeros(0, dtype=np.int64), np.zeros(0),
                  np.zeros(1, dtype=np.int64), np.zeros(0, dtype=np.int64),
                  np.zeros(0, dtype=np.int8), 0)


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


def commands(cfg, st: State, v_cmd: np.ndarray, actions: Actions | None) -> Commands:
    """The step's commands: the desired velocities with ``actions``' velocities in
    (clipped to each group's ``v_max / u1_margin``, as the model's own are, :func:`clipped`),
    dead prey still, and the raw unicycle inputs, if any."""
    if actions is None:
        return Commands(v_cmd, *_NO_RAW)
    N = st.n_prey
    raw = _NO_RAW
    if actions.velocity is not None:
        v_ext = np.ascontiguousarray(actions.velocity, dtype=float)
        margin = cfg.vehicle.u1_margin
        v_cmd = clipped(v_ext, actions.mask, v_cmd, N, command_max(margin, cfg.prey.v_max),
                        command_max(margin, cfg.predators.v_max))
    if actions.inputs is not None:
        if cfg.sim.mode != "unicycle":
            raise ValueError("raw unicycle inputs need sim.mode = unicycle")
        raw = (np.ascontiguousarray(actions.mask, dtype=bool),
               np.ascontiguousarray(actions.inputs, dtype=float), True)
    movable = np.concatenate([st.alive, np.ones((st.batch, st.mode.shape[1]), dtype=bool)],
                             axis=1)
    return Commands(np.where(movable[..., None], v_cmd, 0.0), *raw)


@njit(cache=True)
def clipped(v_ext, mask, v_cmd, N, v_prey, v_pred):
    """``v_cmd`` with the masked vehicles' external velocities in, each held to its
    group's limit ``v_prey`` or ``v_pred`` (:func:`~baitball.models.planar.clip_command`)."""
    out = v_cmd.copy()
    for b in range(v_ext.shape[0]):
        for i in range(v_ext.shape[1]):
            if mask[b, i]:
                out[b, i, 0], out[b, i, 1] = clip_command(v_ext[b, i, 0], v_ext[b, i, 1],
                                                          v_prey if i < N else v_pred)
    return out


def new_state(st: State, lists: dict | None = None) -> State:
    """A state for the step after ``st``'s: packed, uninitialised, but the messages (the
    ring goes on: a copy) and ``home``; ``lists``: list fields of other room."""
    shapes = {k: (lists or {}).get(k, a) for k, a in st.arrays().items()}
    _, views = layout.pack(shapes, copy=False)
    views.update({k: getattr(st, k).copy() for k in layout.SHARED})
    views["home"][...] = st.home
    return State(n_prey=st.n_prey, **views)


def _packed(st: State) -> tuple:
    # the buffers of st, packed if it is not (a hand-built state: a copy)
    bufs = st.buffers()
    return bufs if bufs is not None else _copied_buffers(st)


def _copied_buffers(st: State) -> tuple:
    bufs, _ = layout.pack(st.arrays())
    return bufs


def _share_ring(st: State, out: State) -> None:
    # out continues st's message ring: the same arrays (a runner's states), or a copy
    for k in layout.SHARED:
        if getattr(out, k) is not getattr(st, k):
            getattr(out, k)[...] = getattr(st, k)


def _freeze(st: State, out: State, names) -> None:
    """Finished episodes keep their rows: the kernels skip them (a sparse list of other
    room kept them when it was made, :func:`_room`)."""
    if st.done.any():
        rows = np.flatnonzero(st.done)
        for k in names:
            a, o = getattr(st, k), getattr(out, k)
            if a is not o and a.shape == o.shape:
                o[rows] = a[rows]


def _fast_call(eng, st: State, out: State, decide: bool, advance: bool, cmd):
    # one call of the fast entry from st into out (packed for the call if it is not)
    bufs = out.buffers()
    target = out
    if bufs is None:
        _, views = layout.pack(out.arrays())
        views.update({k: getattr(out, k) for k in layout.SHARED})
        target = State(n_prey=out.n_prey, **views)
    if decide:
        _share_ring(st, target)
    if cmd is None:
        cmd = Commands(target.vel_cmd, *_NO_RAW)
    _run(_fast, st.batch, decide, advance, eng.cfg.sim.mode == "unicycle",
         st.n_prey > CELL_THRESHOLD, eng._prm, eng._world, eng.streams, st.n_prey,
         st.mode.shape[1], _packed(st), target.buffers(), target.msg, target.bad, *cmd)
    if target is not out:  # out is not packed: the results copied into its arrays
        for k, a in target.arrays().items():
            if k not in layout.SHARED:
                getattr(out, k)[...] = a


def _no_commands(st: State) -> Commands:
    return Commands(np.zeros((st.batch, st.pos.shape[1], 2)), *_NO_RAW)


#: Skin [m] of the sparse backend's prey neighbour lists: the pairs within max(r_c, r) +
#: skin, of all prey, are listed once and filtered every step until some prey has moved
#: skin / 2 from where the list was made (Verlet lists; 0 turns them off). The pairs in
#: range, and so the results, are the same either way.
VERLET_SKIN = 1.0


class Verlet(NamedTuple):
    """An episode's Verlet list: the pairs within the radius + ``skin`` of all prey
    (CSR ``ptr, idx``) where they were, ``x``."""

    x: np.ndarray
    ptr: np.ndarray
    idx: np.ndarray
    skin: float


def _sparse_lists(eng, b, use_cells, x, alive, escaped, xp) -> Lists:
    """The neighbour lists of episode ``b`` of a sparse engine, through its Verlet list
    (``eng.verlet``)."""
    p = eng._params
    R = neighbour_radius.py_func(p)
    world, occl = eng._world, occludes.py_func(p, eng._world)
    if VERLET_SKIN <= 0:
        return Lists(*structures(use_cells, R, p.prey_r_d, p.predators_r_sense, x, alive,
                                 escaped, xp, world, occl))
    v = eng.verlet.get(b)
    if v is None or v.x.shape != x.shape or v.skin != VERLET_SKIN \
            or moved_far(x, v.x, VERLET_SKIN / 2):
        everyone = np.ones(x.shape[0], dtype=bool)
        ptr, idx, _ = prey_pairs(use_cells, make_grid(use_cells, x, everyone, R + VERLET_SKIN),
                                 x, everyone, R + VERLET_SKIN)
        v = eng.verlet[b] = Verlet(x.copy(), ptr, idx, VERLET_SKIN)
    return Lists(*structures_listed(use_cells, R, p.prey_r_d, p.predators_r_sense, x, alive,
                                    escaped, xp, v.ptr, v.idx, world, occl))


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


def _sparse_decided(eng, st: State, rows) -> tuple[State, dict]:
    # the next state with the lists' room the step can fill, bound by the sensing lists
    N = st.n_prey
    structs = {}
    room = np.array([(getattr(st, names[0]) >= 0).sum(axis=1) for names in LISTS])
    for b in rows:
        S = _sparse_lists(eng, b, N > CELL_THRESHOLD, st.pos[b, :N], st.alive[b],
                          st.escaped[b], st.pos[b, N:])
        structs[b] = S
        # k hears p only through a neighbour l that detects p
        room[0, b] += np.diff(S.ptr)[S.sidx[(S.sflag & 2) > 0]].sum()
        # the food, the nodes of interest, one per sighting and one per detection
        room[1, b] = N + st.mode.shape[1] + ((S.sflag & 1) > 0).sum() + ((S.sflag & 2) > 0).sum()
    lists = {}
    for names, cap in zip(LISTS, room):
        lists.update(_room(st, names, max(int(cap.max()), 1)))
    new = new_state(st, lists)
    for k, a in lists.items():
        setattr(new, k, a)
    return new, structs


def _sparse_steps(eng, st: State, decide: bool, advance: bool, cmd, new=None) -> State:
    """A step of a sparse engine, episode by episode: decided (into a new state), advanced
    (into ``new``), or both."""
    rows = np.flatnonzero(~st.done)
    structs = {}
    if decide:
        new, structs = _sparse_decided(eng, st, rows)
    if cmd is None:
        cmd = Commands(new.vel_cmd, *_NO_RAW)
    old_g, new_g = layout.groups(st), layout.groups(new)
    for b in rows:
        _sparse(int(b), decide, advance, eng.cfg.sim.mode == "unicycle",
                st.n_prey > CELL_THRESHOLD, eng._prm, eng._world, eng.streams, old_g, new_g,
                structs.get(b, _NO_LISTS), cmd)
    if decide:
        for names in LISTS:
            n = max(int((getattr(new, names[0]) >= 0).sum(axis=1).max()), 1)
            for k in names:
                setattr(new, k, np.ascontiguousarray(getattr(new, k)[:, :n]))
    return new


def decide(eng, st: State) -> Decision:
    """``engine.decide``: the behaviours' memory and commands, in a new state."""
    if eng.backend == "sparse":
        new = _sparse_steps(eng, st, True, False, None)
    else:
        new = new_state(st)
        _fast_call(eng, st, new, True, False, _no_commands(st))
    _freeze(st, new, layout.DECIDED + ("vel_cmd",))
    return Decision({k: getattr(new, k) for k in layout.DECIDED}, new.vel_cmd,
                    in_play(st.alive, st.escaped), new)


def advance(eng, st: State, dec: Decision, actions=None, out: State | None = None) -> State:
    """``engine.advance`` (into ``out``'s arrays when given)."""
    # the decided state, advanced once; a decision advanced again starts a state anew
    new, dec.state = dec.state, None
    if out is not None and out is not new:
        for k in layout.DECIDED:
            a = dec.memory[k]
            if getattr(out, k).shape == a.shape:
                getattr(out, k)[...] = a
            else:  # a sparse list of other room
                setattr(out, k, a.copy())
        new = out
    elif new is None:
        new = new_state(st, dec.memory)
        for k, a in dec.memory.items():
            getattr(new, k)[...] = a
    cmd = commands(eng.cfg, st, dec.v_cmd, actions)
    if eng.backend == "sparse":
        _sparse_steps(eng, st, False, True, cmd, new)
    else:
        _fast_call(eng, st, new, False, True, cmd)
    _freeze(st, new, layout.ADVANCED)
    return new


def step(eng, st: State, actions: Actions | None = None, out: State | None = None) -> State:
    """``engine.step``."""
    if actions is not None:
        return advance(eng, st, decide(eng, st), actions, out)
    if eng.backend == "sparse":
        new = _sparse_steps(eng, st, True, True, None)
        if out is not None:
            for k, a in new.arrays().items():
                if k in LISTED:
                    setattr(out, k, a)
                else:
                    getattr(out, k)[...] = a
            new = out
    else:
        new = new_state(st) if out is None else out
        _fast_call(eng, st, new, True, True, None)
    _freeze(st, new, _WRITTEN)
    return new


def packed_args(eng, st: State, out: State) -> tuple:
    """The arguments of a step of the fast backend from the packed ``st`` into the packed
    ``out`` (sharing ``st``'s messages), made once: a runner then steps with
    ``step_packed(args, st, out)``."""
    cmd = Commands(out.vel_cmd, *_NO_RAW)
    return (st.batch, True, True, eng.cfg.sim.mode == "unicycle",
            st.n_prey > CELL_THRESHOLD, eng._prm, eng._world, eng.streams, st.n_prey,
            st.mode.shape[1], st.buffers(), out.buffers(),
            out.msg, out.bad, *cmd)


def step_packed(args: tuple, st: State, out: State) -> None:
    """A step with :func:`packed_args`'s arguments; finished rows of ``st`` kept."""
    _run(_fast, *args)
    _freeze(st, out, _WRITTEN)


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
                d = norm(xp[b, q, 0] - x[b, n, 0], xp[b, q, 1] - x[b, n, 1])
                seen += sees(d, r_sense)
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
                if sees(norm(xp[b, q, 0] - x[b, n, 0], xp[b, q, 1] - x[b, n, 1]), r_sense):
                    s0 += x[b, n, 0] + sigma_g * noise[m]
                    s1 += x[b, n, 1] + sigma_g * noise[m + 1]
                    m += 2
                    cnt += 1
            if cnt > 0:
                xg[b, q, 0], xg[b, q, 1] = s0 / cnt, s1 / cnt
            else:
                xg[b, q, 0], xg[b, q, 1] = fallback[b, 0], fallback[b, 1]
