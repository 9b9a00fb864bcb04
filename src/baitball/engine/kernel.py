"""The stepping kernel: one navigation step of one episode, as a sequence of phases.

:func:`decide_episode` is MODEL.md's order, one phase each: sense (the neighbour lists,
found by :mod:`.neighbours`, handed in), the school's estimates (ATC of the food and the
school's velocity), the alarms (one-hop), the school's behaviour, the pod's estimates
(x^g by ATC, the prey's tracks), the pod's state machine (skipped under a plug-in pod),
the pod's targets (the node of interest by LMS), the pod's behaviour, the commands' speed
limit, the food's motion.
:func:`advance_episode`: the kill candidates, the motion (point mass, or the unicycles'
references, tracking laws and integration), the kills, the events.

Every phase reads the state before the step (``old``) and writes the state after it
(``new``), both :data:`~.layout.Groups` of the batch's arrays (:mod:`.layout`), for
episode ``b``; what passes between phases besides is named (the namedtuples below). Every
rule is a function of :mod:`baitball.models`; a phase only loops over agents. The
messages (``new.messages``) are a ring written in place: the batch hands the kernel the
same arrays as old and new.
"""

from __future__ import annotations

import math
from collections import namedtuple

import numpy as np
from numba import njit

from ..models import (control, dynamics, estimation, events, food as fd, hunting as hu,
                      links as lk, obstacles as ob, predators as pm, prey as pr,
                      schooling as sc)
from ..models.spacing import clearance, school_radius, spacing_separation
from ..models.planar import TINY, clip, norm, segment_distance, sort_small
from .neighbours import candidates, make_grid, prey_pairs


#: A phase, or a part of one: inlined into the step by numba (its IR, not a call), so
#: that the groups of arrays it takes are not passed as arguments, and LLVM optimises the
#: step once; a phase called alone (a test) compiles on its own.
phase = njit(cache=True, inline="always")


def _named(name, fields):
    cls = namedtuple(name, fields)
    cls.__module__ = __name__  # numba's cache pickles the type by reference
    return cls


#: The neighbour lists of the step (:func:`~.neighbours.structures`): prey pairs (CSR
#: ``ptr, idx, dist``) and the sensing lists by predator (``sptr, sidx, sflag``; bit 1 the
#: predator sees the prey, bit 2 the prey detects it; ``n_det`` detections).
Lists = _named("Lists", ("ptr", "idx", "dist", "sptr", "sidx", "sflag", "n_det"))
#: The step's normals (``buf``) and where each use starts in it (:func:`draws`).
Draws = _named("Draws", ("buf", "food", "dist", "unit", "tie", "threat", "sight", "walk",
                         "links", "pod_links", "strategy", "size"))
#: The held measurement noise (``estimation.held_noise``): the last step's list
#: (``hk, hz``), looked up within the window ``win``, and this step's (``nk, nz``), kept
#: when the next step shares the window (``keep``).
Window = _named("Window", ("hk", "hz", "nk", "nz", "win", "keep"))
#: Who is in play: ``act`` the prey in the arena alive, ``member`` the school's network
#: (the prey in play during the hunt, the survivors after it), ``hunting`` any in play,
#: ``back`` the survivors fly back to the food (the hunt over and the pod home).
Play = _named("Play", ("act", "member", "hunting", "back"))
#: The message ring's slot of this step, its length and the oldest age a message has.
Ring = _named("Ring", ("slot", "H", "age_max"))
#: The live threats of each prey (CSR by prey): predator ``tp``, known position ``txy``.
Threats = _named("Threats", ("tptr", "tp", "txy"))
#: The prey each predator sees (CSR by predator): prey ``vn``, measured position
#: ``vx, vy``, its tracked distances from the predator's x^g (``dg``) and from it (``dd``).
Sightings = _named("Sightings", ("vptr", "vn", "vx", "vy", "dg", "dd"))
#: The pod's graph, all pairs: CSR ``pptr, pidx``, distances ``pdist`` (inf where an
#: obstacle cuts the link), ATC weights ``ap``.
PodGraph = _named("PodGraph", ("pptr", "pidx", "pdist", "ap"))
#: The kill candidates: the prey within reach of each predator over the step (CSR
#: ``cptr, cn``) and the least distance ``kd`` of each pair along the step.
Reach = _named("Reach", ("cptr", "cn", "kd"))


@njit(cache=True)
def neighbour_radius(p):
    """Prey pairs are listed within ``max(r_c, r)``: the network and the spacing."""
    return max(p.prey_r_c, p.prey_r)


@njit(cache=True)
def occludes(p, world):
    """Do the world's obstacles block sight and links (``world.occlusion``; unset: when
    there are obstacles)?"""
    return p.world_occlusion != 0 and ob.count(world) > 0


@njit(cache=True)
def history(p):
    """Steps of messages the networks keep, ``H`` (the longest delay, and the current)."""
    return max(p.prey_links_delay, p.predators_links_delay) + 1


@njit(cache=True)
def draws(p, N, P, lists, buf):
    """The layout of the step's normals in ``buf`` (grown when short): 2 per prey (the
    food), per predator 1 distance, 2 direction and 1 coin, 2 per detection of a predator
    by a prey, 2 per prey seen by a predator (in the lists' order), 2 for a random-walk
    food, those of the imperfect links (prey links by list entry, the prey's bursts, pod
    links by ordered pair, the pod's bursts), then a prey strategy's, one per prey
    (:func:`~baitball.models.schooling.draws`). Only ``size`` normals are drawn."""
    nvis = 0
    for f in lists.sflag:
        if f & 1:
            nvis += 1
    threat = 2 * N + 4 * P
    sight = threat + 2 * lists.n_det
    walk = sight + 2 * nvis
    links = walk + (2 if p.food_motion_kind == fd.RANDOM_WALK else 0)
    pod_links = links + lists.idx.shape[0] * lk.draws_per_link(
        p.prey_links_loss, p.prey_links_burst, p.prey_links_delay_random, p.prey_links_delay)
    pod_links += N if p.prey_links_burst else 0
    strategy = pod_links + P * P * lk.draws_per_link(
        p.predators_links_loss, p.predators_links_burst, p.predators_links_delay_random,
        p.predators_links_delay) + (P if p.predators_links_burst else 0)
    size = strategy + (N if sc.draws(p.prey_strategy) else 0)
    if size > buf.shape[0]:
        buf = np.empty(size)
    return Draws(buf, 0, 2 * N, 2 * N + P, 2 * N + 3 * P, threat, sight, walk, links,
                 pod_links, strategy, size)


@njit(cache=True)
def _grown(a, cap):
    # a list that grows: a's items at the head of a new array of cap. Loops, not slice
    # assignment, which costs a second of numba's compile time
    out = np.empty(cap, dtype=a.dtype)
    for i in range(a.shape[0]):
        out[i] = a[i]
    return out


@njit(cache=True)
def _grown2(a, cap):
    # _grown of a list of points
    out = np.empty((cap, 2))
    for i in range(a.shape[0]):
        out[i, 0], out[i, 1] = a[i, 0], a[i, 1]
    return out


@njit(cache=True)
def _ring_slot(t, dt, H):
    # the ring's slot of the step at t, and the step's index (the oldest a message is)
    age_max = int(t / dt + 0.5)
    return Ring(age_max % H, H, age_max)


# --- sense ------------------------------------------------------------------------------

@phase
def who_plays(b, p, N, P, old):
    """Phase *sense*: who is in play (:data:`Play`; ``events.in_play``), whether the hunt
    is on (``events.hunt_on``), and whether the survivors fly back: only once the hunt
    is over and every predator is home, so that no survivor crosses a predator's way
    home (docs/model.md §4.7)."""
    act = np.empty(N, dtype=np.bool_)
    any_active = False
    for k in range(N):
        act[k] = events.in_play(old.school.alive[b, k], old.school.escaped[b, k])
        any_active = any_active or act[k]
    hunting = events.hunt_on(any_active, old.clock.t[b], p.predators_t_hunt)
    member = np.empty(N, dtype=np.bool_)
    for k in range(N):  # during the hunt the network is the prey in the arena
        member[k] = act[k] if hunting else old.school.alive[b, k]
    home = not hunting
    for q in range(P):
        home = home and events.at(old.vehicles.pos[b, N + q, 0], old.vehicles.pos[b, N + q, 1],
                                  old.pod.home[b, q, 0], old.pod.home[b, q, 1],
                                  p.sim_home_tol)
    return Play(act, member, hunting, home)


@phase
def held_window(b, p, old, new):
    """Phase *sense*: the held measurement noise of the step (:data:`Window`). The list
    fills in ascending key order: the food by prey, the detections by prey then predator,
    the sightings by predator then prey (the sensing lists' order), the targets by
    predator."""
    dt, hold, t = p.sim_dt, p.sim_noise_hold, old.clock.t[b]
    win = estimation.noise_window(t, dt, hold)
    key, held = old.held.held_key, old.held.held
    n_held = 0
    while n_held < key.shape[1] and key[b, n_held] >= 0:
        n_held += 1
    if n_held > 0 and held[b, 0, 3] != win:
        n_held = 0
    keep = estimation.noise_window(t + dt, dt, hold) == win
    nkey = new.held.held_key
    return Window(key[b, :n_held], held[b], nkey[b, :nkey.shape[1] if keep else 0],
                  new.held.held[b], win, keep)


@phase
def _held(w, m, kind, N, P, observer, target, z0, z1, z2):
    # the noise of one measurement, the m-th of the step (estimation.held_noise)
    return estimation.held_noise(w.hk, w.hz, w.nk, w.nz, m,
                                 estimation.held_key(kind, N, P, observer, target), w.win,
                                 z0, z1, z2)


@njit(cache=True)
def _close_window(keys, vals, m):
    # this step's held list ends after its m entries: the free entries cleared (keys -1)
    for i in range(m, keys.shape[0]):
        keys[i] = -1
        for c in range(vals.shape[1]):
            vals[i, c] = 0.0


# --- the networks' messages -------------------------------------------------------------

@phase
def _messages(p, b, noise, o, ptr, idx, n, first, psi, extra, msgs, ring, arrived, age, loss,
              burst, burst_s, bad_share, delay, delay_random):
    """One network's messages of the step (:mod:`baitball.models.links`): each node's
    ``psi`` (and ``extra``: the school velocity's psi, or the sender's position) into
    the ring ``msgs.msg[b, slot, first + i]``, each receiver's burst state, and for each
    list entry whether its message arrived and how old it is. ``o``: the offset of the
    network's draws in ``noise``; returns the offset after them."""
    msg, bad = msgs.msg, msgs.bad
    for i in range(n):
        msg[b, ring.slot, first + i, 0], msg[b, ring.slot, first + i, 1] = psi[i, 0], psi[i, 1]
        msg[b, ring.slot, first + i, 2], msg[b, ring.slot, first + i, 3] = extra[i, 0], \
            extra[i, 1]
    per = lk.draws_per_link(loss, burst, delay_random, delay)
    o_burst = o + per * idx.shape[0]
    if burst:
        for i in range(n):
            bad[b, first + i] = lk.burst_step(bad[b, first + i], noise[o_burst + i], burst_s,
                                              bad_share, p.sim_dt)
    for k in range(n):
        for q in range(ptr[k], ptr[k + 1]):
            zl = noise[o + per * q] if loss > 0.0 else 0.0
            zd = noise[o + per * q + per - 1] if per > 0 else 0.0
            if idx[q] == k:
                arrived[q], age[q] = True, 0
            else:
                arrived[q], age[q] = lk.message(loss, delay, delay_random, zl, zd,
                                                bad[b, first + k], ring.age_max)
    return o_burst + (n if burst else 0)


@njit(cache=True)
def _heard_lists(lists, arrived):
    # the prey's neighbour lists of the entries whose message arrived
    ptr, idx, dist = lists.ptr, lists.idx, lists.dist
    n = ptr.shape[0] - 1
    nptr = np.zeros(n + 1, dtype=np.int64)
    nidx, nd = np.empty(idx.shape[0], dtype=np.int64), np.empty(idx.shape[0])
    m = 0
    for k in range(n):
        for q in range(ptr[k], ptr[k + 1]):
            if arrived[q]:
                nidx[m], nd[m] = idx[q], dist[q]
                m += 1
        nptr[k + 1] = m
    return nptr, nidx[:m].copy(), nd[:m].copy()


# --- the school: estimates, alarms, behaviour (§4) --------------------------------------

@phase
def _school_adapt(b, p, N, P, old, play, noise, window, m_h):
    # each prey's adapt step of w_k (its food measurement) and v^g_k (its velocity)
    x, sch = old.vehicles.pos[b], old.school
    food_x, food_y = old.food.food[b, 0], old.food.food[b, 1]
    sqk = math.sqrt(p.prey_kappa)
    mu, nu = estimation.gain(p.prey_mu, p.sim_dt), estimation.gain(p.prey_nu, p.sim_dt)
    psi_w, psi_v = np.empty((N, 2)), np.empty((N, 2))
    for k in range(N):
        wx, wy = sch.w[b, k, 0], sch.w[b, k, 1]
        if sch.alive[b, k]:
            e0, e1, _ = _held(window, m_h, estimation.FOOD, N, P, k, 0,
                              noise.buf[noise.food + 2 * k], noise.buf[noise.food + 2 * k + 1],
                              0.0)
            m_h += 1
            qx, qy = estimation.noisy_food(food_x, food_y, x[k, 0], x[k, 1], sqk, e0, e1)
            psi_w[k, 0], psi_w[k, 1] = estimation.adapt(wx, wy, qx, qy, mu)
        else:
            psi_w[k, 0], psi_w[k, 1] = wx, wy
        gx, gy = sch.vg[b, k, 0], sch.vg[b, k, 1]
        if play.member[k]:
            psi_v[k, 0], psi_v[k, 1] = estimation.adapt(
                gx, gy, old.vehicles.vel[b, k, 0], old.vehicles.vel[b, k, 1], nu)
        else:
            psi_v[k, 0], psi_v[k, 1] = gx, gy
    return psi_w, psi_v, m_h


@phase
def school_estimates(b, p, N, P, old, new, lists, play, noise, window, ring, m_h):
    """Phase *estimate the school* (§4.1-4.3): ATC of the food estimate ``w_k`` and the
    school velocity ``v^g_k`` over the links that carried a message (docs/model.md §9).
    Returns the lists the alarm goes over (the links heard) and the held-noise count."""
    ptr, idx = lists.ptr, lists.idx
    a = np.empty(idx.shape[0])
    estimation.network_weights(p.prey_weights, play.member, ptr, idx, lists.dist, p.prey_r_c,
                               a)
    psi_w, psi_v, m_h = _school_adapt(b, p, N, P, old, play, noise, window, m_h)
    lossy = lk.imperfect(p.prey_links_loss, p.prey_links_burst, p.prey_links_delay)
    arrived = np.ones(idx.shape[0] if lossy else 0, dtype=np.bool_)
    age = np.zeros(idx.shape[0] if lossy else 0, dtype=np.int64)
    if lossy:  # which messages arrive, how old
        _messages(p, b, noise.buf, noise.links, ptr, idx, N, 0, psi_w, psi_v, new.messages,
                  ring, arrived, age, p.prey_links_loss, p.prey_links_burst,
                  p.prey_links_burst_s, p.prey_links_bad_share, p.prey_links_delay,
                  p.prey_links_delay_random)
    w, vg, hist = new.school.w, new.school.vg, new.messages.msg[b]
    for k in range(N):
        if not old.school.alive[b, k]:  # dead prey are in no list: a_kk = 1
            w[b, k, 0], w[b, k, 1] = psi_w[k, 0], psi_w[k, 1]
            vg[b, k, 0], vg[b, k, 1] = psi_v[k, 0], psi_v[k, 1]
        elif lossy:
            w[b, k, 0], w[b, k, 1] = lk.combine_heard(ptr, idx, a, arrived, age, hist,
                                                      ring.slot, ring.H, k, 0)
            vg[b, k, 0], vg[b, k, 1] = lk.combine_heard(ptr, idx, a, arrived, age, hist,
                                                        ring.slot, ring.H, k, 2)
        else:
            w[b, k, 0], w[b, k, 1] = estimation.combine(ptr, idx, a, psi_w, k)
            vg[b, k, 0], vg[b, k, 1] = estimation.combine(ptr, idx, a, psi_v, k)
    heard = _heard_lists(lists, arrived) if lossy else (ptr, idx, lists.dist)
    return heard, m_h


@phase
def _detections(N, P, lists, noise, window, m_h):
    # the predators each prey detects (CSR by prey, ascending) and each detection's noise
    sptr, sidx, sflag = lists.sptr, lists.sidx, lists.sflag
    dptr = np.zeros(N + 1, dtype=np.int64)
    for j in range(sidx.shape[0]):
        if sflag[j] & 2:
            dptr[sidx[j] + 1] += 1
    for k in range(N):
        dptr[k + 1] += dptr[k]
    dfill = dptr[:-1].copy()
    dp = np.empty(max(lists.n_det, 1), dtype=np.int64)
    for q in range(P):
        for j in range(sptr[q], sptr[q + 1]):
            if sflag[j] & 2:
                l = sidx[j]
                dp[dfill[l]] = q
                dfill[l] += 1
    thr = np.empty((max(lists.n_det, 1), 2))  # in dp's order
    for l in range(N):
        for jd in range(dptr[l], dptr[l + 1]):
            thr[jd, 0], thr[jd, 1], _ = _held(window, m_h, estimation.THREAT, N, P, l, dp[jd],
                                              noise.buf[noise.threat + 2 * jd],
                                              noise.buf[noise.threat + 2 * jd + 1], 0.0)
            m_h += 1
    return dptr, dp, thr, m_h


@phase
def _old_alarms(b, N, P, key):
    # the old list's entries of each prey (CSR by prey)
    kptr = np.zeros(N + 1, dtype=np.int64)
    n_old = 0
    while n_old < key.shape[1] and key[b, n_old] >= 0:
        kptr[key[b, n_old] // P + 1] += 1
        n_old += 1
    for k in range(N):
        kptr[k + 1] += kptr[k]
    return kptr


@phase
def _alarm_entry(b, p, q, heard_now, src, dptr, dp, thr, xp, alarm_pos, alarm_ttl, qo):
    # prey k's knowledge of predator q: its known position and old life
    if heard_now:
        l = src[q]
        jdet = dptr[l]  # rank of the detection (l, q): its noise
        while dp[jdet] != q:
            jdet += 1
        sig = p.prey_sigma_p
        return xp[q, 0] + sig * thr[jdet, 0], xp[q, 1] + sig * thr[jdet, 1], 0.0
    return alarm_pos[b, qo, 0], alarm_pos[b, qo, 1], alarm_ttl[b, qo]


@phase
def alarms(b, p, N, P, old, new, lists, heard, play, noise, window, m_h):
    """Phase *alarms* (§4.6): each prey's knowledge of the predators, its own detections
    and its neighbours' one-hop alarm over the links heard, merged with what it knew (the
    alarm list, ascending key); returns the live threats of the prey in play
    (:data:`Threats`) and the held-noise count."""
    hptr, hidx, hpd = heard
    dptr, dp, thr, m_h = _detections(N, P, lists, noise, window, m_h)
    xp = old.vehicles.pos[b, N:]
    best, src = np.full(P, np.inf), np.full(P, -1, dtype=np.int64)
    heard_q = np.empty(P, dtype=np.int64)
    tptr, tp, txy = np.zeros(N + 1, dtype=np.int64), np.empty(16, dtype=np.int64), \
        np.empty((16, 2))
    key, pos_old, ttl_old_ = old.alarms.alarm_key, old.alarms.alarm_pos, old.alarms.alarm_ttl
    kptr = _old_alarms(b, N, P, key)
    out_key, out_pos, out_ttl = new.alarms.alarm_key, new.alarms.alarm_pos, \
        new.alarms.alarm_ttl
    m, n_new = 0, 0
    for k in range(N):
        nh = pr.alarm_sources(k, play.member, hptr, hidx, hpd, p.prey_r_c, dptr, dp, best, src,
                              heard_q)
        if m + P > tp.shape[0]:
            tp, txy = _grown(tp[:m], 2 * (m + P)), _grown2(txy[:m], 2 * (m + P))
        i, qo = 0, kptr[k]  # k's old entries (ascending predator) merged with what it hears
        while i < nh or qo < kptr[k + 1]:
            p_new = heard_q[i] if i < nh else P
            p_old = key[b, qo] - k * P if qo < kptr[k + 1] else P
            q = min(p_new, p_old)
            px, py, ttl_old = _alarm_entry(b, p, q, q == p_new, src, dptr, dp, thr, xp,
                                           pos_old, ttl_old_, qo)
            i, qo = i + (q == p_new), qo + (q == p_old)
            ttl = pr.alarm_memory(ttl_old, q == p_new, p.prey_t_alarm, p.sim_dt)
            if pr.alarm_live(ttl, q == p_new):
                out_key[b, n_new] = k * P + q
                out_pos[b, n_new, 0], out_pos[b, n_new, 1] = px, py
                out_ttl[b, n_new] = ttl
                n_new += 1
                if play.act[k]:
                    tp[m], txy[m, 0], txy[m, 1] = q, px, py
                    m += 1
        for i in range(nh):
            src[heard_q[i]], best[heard_q[i]] = -1, np.inf
        tptr[k + 1] = m
    for i in range(n_new, out_key.shape[1]):  # the free entries, cleared
        out_key[b, i] = -1
        out_pos[b, i, 0], out_pos[b, i, 1], out_ttl[b, i] = 0.0, 0.0, 0.0
    return Threats(tptr, tp, txy), m_h


@phase
def school_behaviour(b, p, world, N, old, new, lists, play, threats, noise):
    """Phase *the school's behaviour* (§4.4-4.7; a plug-in strategy, docs/model.md §10):
    each prey's desired velocity, round the obstacles, into ``new.vehicles.vel_cmd``.
    Once the hunt is over the survivors no longer evade the pod going home: they forage,
    clear of the predators, as the escaped prey fly back (docs/model.md §4.7)."""
    x, vel = old.vehicles.pos[b, :N], old.vehicles.vel[b]
    ptr, idx, pd_ = lists.ptr, lists.idx, lists.dist
    w, vg, v = new.school.w[b], new.school.vg[b], new.vehicles.vel_cmd[b]
    tptr, tp, txy = threats
    edge = p.sim_arena + p.sim_escape_band
    lam, vmax, gam_sep = p.prey_lambda_, p.prey_v_max, p.prey_gamma_sep
    strategy, obstacles = p.prey_strategy, ob.count(world) > 0
    reach = dynamics.brake_reach(p.prey_clearance, p.vehicle_t_brake, vmax)
    for k in range(N):
        if not old.school.alive[b, k]:
            v[k, 0], v[k, 1], new.vehicles.detour[b, k] = 0.0, 0.0, 0.0
            continue
        tx, ty, sx, sy = spacing_separation(k, x, ptr, idx, pd_, play.member, p.prey_r,
                                            p.prey_r_c, p.prey_r)
        push_x, push_y = pr.push(tx, ty, sx, sy, p.prey_gamma, gam_sep)
        if old.school.escaped[b, k] or not play.hunting:
            # clear of the predators: outside, and on the way back once the hunt is over
            cx, cy = clearance(x[k, 0], x[k, 1], old.vehicles.pos[b, N:], p.prey_r)
            sx, sy = sx + cx, sy + cy
            push_x, push_y = push_x + gam_sep * cx, push_y + gam_sep * cy
        if old.school.escaped[b, k] and not play.back:
            vx, vy = pr.hover(x[k, 0], x[k, 1], edge, gam_sep * sx, gam_sep * sy, lam, vmax)
        elif strategy != sc.PAPER and play.hunting:
            xi = noise.buf[noise.strategy + k] if sc.draws(strategy) else 0.0
            vx, vy = sc.velocity(p, k, x, vel[:N], ptr, idx, pd_, play.member, txy, tp,
                                 tptr[k], tptr[k + 1], vel[N:], w[k, 0], w[k, 1], vg[k, 0],
                                 vg[k, 1], push_x, push_y, xi)
        elif tptr[k + 1] > tptr[k] and play.hunting:  # after it, the pod is no threat
            vx, vy = pr.evade(x[k, 0], x[k, 1], txy, tp, tptr[k], tptr[k + 1], vel[N:],
                              push_x, push_y, p.prey_lambda_e, p.prey_eta, vmax)
        else:
            vx, vy = pr.forage(x[k, 0], x[k, 1], w[k, 0], w[k, 1], vg[k, 0], vg[k, 1], push_x,
                               push_y, lam, p.prey_beta, vmax)
        v[k, 0], v[k, 1], new.vehicles.detour[b, k] = vx, vy, 0.0
        if obstacles:  # (without, avoid returns v: the call, and its references, spared)
            side = old.vehicles.detour[b, k]
            for j in range(ptr[k], ptr[k + 1]):  # the lower index keeps its side
                l = idx[j]
                if l < k and old.school.alive[b, l]:
                    side = ob.give_way(side, x[k, 0], x[k, 1], x[l, 0], x[l, 1],
                                       old.vehicles.detour[b, l], reach)
            v[k, 0], v[k, 1], new.vehicles.detour[b, k] = ob.avoid(
                world, x[k, 0], x[k, 1], vx, vy, side, p.world_r_avoid, p.world_k_avoid,
                vmax)


# --- the pod: estimates (§5.2) ----------------------------------------------------------

@phase
def _sightings(b, p, N, P, old, lists, noise, window, m_h):
    # the prey each predator sees and their measured positions, by predator
    x, sptr, sidx, sflag = old.vehicles.pos[b, :N], lists.sptr, lists.sidx, lists.sflag
    n = max(sidx.shape[0], 1)
    vptr, vn = np.zeros(P + 1, dtype=np.int64), np.empty(n, dtype=np.int64)
    vx, vy = np.empty(n), np.empty(n)
    m = 0
    for q in range(P):
        for j in range(sptr[q], sptr[q + 1]):
            if sflag[j] & 1:
                k, off = sidx[j], noise.sight + 2 * m
                e0, e1, _ = _held(window, m_h, estimation.SIGHT, N, P, q, k, noise.buf[off],
                                  noise.buf[off + 1], 0.0)
                m_h += 1
                vn[m] = k
                vx[m] = x[k, 0] + p.predators_sigma_g * e0
                vy[m] = x[k, 1] + p.predators_sigma_g * e1
                m += 1
        vptr[q + 1] = m
    return vptr, vn[:max(m, 1)], vx[:max(m, 1)], vy[:max(m, 1)], m_h


@phase
def pod_graph(b, p, world, N, P, old):
    """The pod's graph: all pairs (P is small) as neighbour lists, a link an obstacle cuts
    no link (and no spacing), with the ATC weights (:data:`PodGraph`)."""
    xp = old.vehicles.pos[b, N:]
    pptr = np.arange(0, P * P + 1, P)
    pidx, pdist = np.empty(P * P, dtype=np.int64), np.empty(P * P)
    for k in range(P):
        for l in range(P):
            pidx[k * P + l] = l
            dx, dy = xp[l, 0] - xp[k, 0], xp[l, 1] - xp[k, 1]
            pdist[k * P + l] = math.sqrt(dx * dx + dy * dy)
    if occludes(p, world):
        for k in range(P):
            for l in range(k + 1, P):
                if ob.blocked(world, xp[k, 0], xp[k, 1], xp[l, 0], xp[l, 1]):
                    pdist[k * P + l], pdist[l * P + k] = np.inf, np.inf
    ap = np.empty(P * P)
    estimation.network_weights(p.predators_weights, np.ones(P, dtype=np.bool_), pptr, pidx,
                               pdist, p.predators_r_comm, ap)
    return PodGraph(pptr, pidx, pdist, ap)


@phase
def _pod_combine(b, p, N, P, old, new, graph, psi, noise, ring):
    # x^g_l by ATC over the pod's links, and where each predator heard the others were
    xp, pptr, pidx, ap = old.vehicles.pos[b, N:], graph.pptr, graph.pidx, graph.ap
    xg, heard = new.pod.xg[b], new.pod.heard[b]
    if not lk.imperfect(p.predators_links_loss, p.predators_links_burst,
                        p.predators_links_delay):
        for k in range(P):
            xg[k, 0], xg[k, 1] = estimation.combine(pptr, pidx, ap, psi, k)
            for l in range(P):
                heard[k, l, 0], heard[k, l, 1] = xp[l, 0], xp[l, 1]
        return
    arr, age = np.ones(P * P, dtype=np.bool_), np.zeros(P * P, dtype=np.int64)
    _messages(p, b, noise.buf, noise.pod_links, pptr, pidx, P, N, psi, xp, new.messages,
              ring, arr, age, p.predators_links_loss,
              p.predators_links_burst, p.predators_links_burst_s,
              p.predators_links_bad_share, p.predators_links_delay,
              p.predators_links_delay_random)
    hist = new.messages.msg[b, :, N:]
    for k in range(P):
        xg[k, 0], xg[k, 1] = lk.combine_heard(pptr, pidx, ap, arr, age, hist, ring.slot,
                                              ring.H, k, 0)
        for l in range(P):
            q = k * P + l
            if l == k:
                heard[k, l, 0], heard[k, l, 1] = xp[k, 0], xp[k, 1]
            elif arr[q] and ap[q] != 0.0:
                j = (ring.slot - age[q]) % ring.H
                heard[k, l, 0], heard[k, l, 1] = hist[j, l, 2], hist[j, l, 3]
            else:
                heard[k, l, 0], heard[k, l, 1] = old.pod.heard[b, k, l, 0], \
                    old.pod.heard[b, k, l, 1]


@phase
def pod_estimates(b, p, world, N, P, old, new, lists, noise, window, ring, m_h):
    """Phase *estimate the pod* (§5.2): the prey each predator sees, its x^g_l by ATC
    over the pod's links, the school's velocity as it sees it (x^g_l's change, smoothed)
    and the pod's track of each prey (the step's measurements averaged, then adapted
    like x^g, so that no decision rests on one noisy sample, MODEL.md §5.2). Returns the
    sightings, the pod's graph and the held-noise count."""
    vptr, vn, vx, vy, m_h = _sightings(b, p, N, P, old, lists, noise, window, m_h)
    mu_g = estimation.gain(p.predators_mu_g, p.sim_dt)
    psi = np.empty((P, 2))
    for q in range(P):
        gx, gy = old.pod.xg[b, q, 0], old.pod.xg[b, q, 1]
        psi[q, 0], psi[q, 1] = gx, gy
        if vptr[q + 1] > vptr[q]:  # the school's part within its diameter of x^g
            w = 2.0 * school_radius(vptr[q + 1] - vptr[q], p.prey_r)
            mx, my = estimation.focus(gx, gy, vx, vy, vptr[q], vptr[q + 1], w)
            psi[q, 0], psi[q, 1] = estimation.adapt(gx, gy, mx, my, mu_g)
    graph = pod_graph(b, p, world, N, P, old)
    _pod_combine(b, p, N, P, old, new, graph, psi, noise, ring)
    xg, xgn = old.pod.xg[b], new.pod.xg[b]
    for k in range(P):
        new.pod.vs[b, k, 0], new.pod.vs[b, k, 1] = estimation.smooth_rate(
            old.pod.vs[b, k, 0], old.pod.vs[b, k, 1], xgn[k, 0] - xg[k, 0],
            xgn[k, 1] - xg[k, 1], p.sim_dt, p.predators_tau_vs)
    _pod_tracks(b, N, old, new, vptr[P], vn, vx, vy, mu_g)
    return _tracked(b, N, P, old, new, vptr, vn, vx, vy), graph, m_h


@phase
def _pod_tracks(b, N, old, new, nvis, vn, vx, vy, mu_g):
    # the pod's track of each prey it sees: the step's measurements averaged, adapted
    sx, sy, cnt = np.zeros(N), np.zeros(N), np.zeros(N)
    for j in range(nvis):
        sx[vn[j]] += vx[j]
        sy[vn[j]] += vy[j]
        cnt[vn[j]] += 1.0
    xm, xm_new = old.pod.xm[b], new.pod.xm[b]
    for n in range(N):
        if cnt[n] > 0:
            xm_new[n, 0], xm_new[n, 1] = estimation.adapt(xm[n, 0], xm[n, 1], sx[n] / cnt[n],
                                                          sy[n] / cnt[n], mu_g)
        else:
            xm_new[n, 0], xm_new[n, 1] = xm[n, 0], xm[n, 1]


@phase
def _tracked(b, N, P, old, new, vptr, vn, vx, vy):
    # the sightings with each seen prey's tracked distance from x^g_l and from x^p_l
    xp, xgn, xm = old.vehicles.pos[b, N:], new.pod.xg[b], new.pod.xm[b]
    dg, dd = np.empty(vn.shape[0]), np.empty(vn.shape[0])
    for q in range(P):
        for j in range(vptr[q], vptr[q + 1]):
            n = vn[j]
            dg[j] = norm(xm[n, 0] - xgn[q, 0], xm[n, 1] - xgn[q, 1])
            dd[j] = norm(xm[n, 0] - xp[q, 0], xm[n, 1] - xp[q, 1])
    return Sightings(vptr, vn, vx, vy, dg, dd)


# --- the pod: the state machine, the targets, the behaviour (§5.3-5.5) ------------------

@phase
def _attack_done(b, p, P, old, play):
    # has the attacker's attack ended (a kill, its target gone, its time up)?
    pod, done = old.pod, False
    for q in range(P):
        gone = pod.target[b, q] >= 0 and not play.act[max(pod.target[b, q], 0)]
        done = done or pm.attack_over(pod.mode[b, q], pod.kills[b, q], gone, old.clock.t[b],
                                      pod.t_entered[b, q], p.predators_t_attack)
    return done


@phase
def _enter(b, q, nw, t, mode, t_entered, new_mode, new_t_entered):
    # predator q's state is nw from now (at t): the time it entered it
    new_mode[b, q] = nw
    entered = nw != mode[b, q]
    new_t_entered[b, q] = t if entered else t_entered[b, q]
    return entered


@phase
def _waited(p, t, t_entered, rr):
    # the attacker's turn (predator rr mod P) has encircled t_wait for open water
    return t - t_entered[rr % t_entered.shape[0]] >= p.predators_t_wait - TINY


@phase
def pod_machine(b, p, N, P, old, new, play, seen, noise):
    """Phase *the pod's state machine* (§5.5): each predator's transition, the trap of an
    outlier, the attacker's turn by round robin once the ring is closed; RETURN once no
    prey is in sight; a predator entering S1 picks its encircle direction."""
    pod, xp, xgn = old.pod, old.vehicles.pos[b, N:], new.pod.xg[b]
    dist_g = np.empty(P)
    for q in range(P):
        dist_g[q] = norm(xgn[q, 0] - xp[q, 0], xgn[q, 1] - xp[q, 1])
    attack_done = _attack_done(b, p, P, old, play)
    nxt, dwell = np.empty(P, dtype=np.int8), np.empty(P, dtype=np.bool_)
    trp, (r_back, r1s, r2s, r_lost) = pod.trap[b].copy(), _pod_radii(p, P, seen)
    for q in range(P):
        dwelt = (old.clock.t[b] - pod.t_entered[b, q]) >= p.predators_t_dwell - TINY
        trap_gone = trp[q] >= 0 and not play.act[max(trp[q], 0)]
        nxt[q], dwell[q] = pm.transition(
            pod.mode[b, q], dwelt, trap_gone,
            pm.trapped_distance(q, trp[q], seen.vptr, seen.vn, seen.dg), attack_done,
            dist_g[q], r_back[q], r1s[q], r_lost[q], p.predators_after_attack)
    visible_any = seen.vptr[P] > 0
    turn = pod.rr[b] % P
    gap = pm.ring_gap(nxt == pm.S1, new.pod.heard[b, turn], xgn[turn, 0], xgn[turn, 1])
    edge = _hunt_edge(p)
    r1, r2 = np.empty(P), np.empty(P)
    for q in range(P):
        r1[q] = pm.orbit(r1s[q], xgn[q, 0], xgn[q, 1], xp[q, 0], xp[q, 1], edge)
        r2[q] = pm.orbit(r2s[q], xgn[q, 0], xgn[q, 1], xp[q, 0], xp[q, 1], edge)
    waited = _waited(p, old.clock.t[b], pod.t_entered[b], pod.rr[b])
    go = pm.attack_turn(nxt, dwell, dist_g, gap, pod.rr[b], r2, p.predators_ring_tol,
                        p.predators_gap_tol, visible_any,
                        pm.in_open_water(r2s[turn], xgn[turn, 0], xgn[turn, 1], edge),
                        waited)
    if go:
        nxt[turn] = pm.S3
    elif pod.tight[b]:  # an outlier is trapped from the tight ring, not the forming one
        r_out, r_far = r_back + p.predators_r_g, np.empty(P)
        for q in range(P):
            r_far[q] = pm.trap_reach(r_out[q], p.predators_r_g, p.predators_r3, r_lost[q])
        pm.select_trap(nxt, dwell, trp, seen.vptr, seen.vn, seen.dg, seen.dd, N, r_out,
                       r_far, p.predators_r2)
    new.pod.rr[b], new.pod.attacks[b] = pod.rr[b] + go, pod.attacks[b] + go
    new.pod.tight[b] = pm.tightens(pod.tight[b], nxt, dist_g, gap, r1,
                                   p.predators_ring_tol, p.predators_gap_tol)
    t, npod = old.clock.t[b], new.pod
    for q in range(P):
        nw = nxt[q] if visible_any and play.hunting else pm.RETURN
        npod.c2[b, q] = pod.c2[b, q]
        if _enter(b, q, nw, t, pod.mode, pod.t_entered, npod.mode, npod.t_entered) \
                and nw == pm.S1:
            tie = 1.0 if noise.buf[noise.tie + q] >= 0 else -1.0
            npod.c2[b, q] = pm.encircle_direction(q, xp, xgn[q, 0], xgn[q, 1], tie)
        npod.trap[b, q] = trp[q] if nw == pm.S2 else -1


@phase
def _pod_radii(p, P, seen):
    # by predator: the school's radius R of the count it sees, and the pod's radii
    # about x^g in the terms of the school's extent (predators.ring_radii): r1, r2, r_lost
    out = np.empty((4, P))
    for q in range(P):
        r = school_radius(seen.vptr[q + 1] - seen.vptr[q], p.prey_r)
        e = pm.school_extent(q, seen.vptr, seen.dg, r, r + p.predators_r_g)
        out[0, q] = r
        out[1, q], out[2, q], out[3, q] = pm.ring_radii(
            e, p.predators_r1, p.predators_r2, p.predators_r_lost, p.predators_ring_clear,
            pm.ring_hold(P, p.prey_r_d))
    return out[0], out[1], out[2], out[3]


@phase
def plugin_machine(b, P, old, new, play, seen):
    """Phase *the pod's state machine* under a plug-in pod (docs/model.md §10): S0 while
    any prey is in sight and the hunt is on, else RETURN; no ring, no trap, no attack."""
    pod, npod, t = old.pod, new.pod, old.clock.t[b]
    npod.rr[b], npod.attacks[b], npod.tight[b] = pod.rr[b], pod.attacks[b], False
    for q in range(P):
        _enter(b, q, pm.S0 if seen.vptr[P] > 0 and play.hunting else pm.RETURN, t,
               pod.mode, pod.t_entered, npod.mode, npod.t_entered)
        npod.c2[b, q], npod.trap[b, q] = pod.c2[b, q], -1


@phase
def pod_targets(b, p, N, P, old, new, seen, noise, window, m_h):
    """Phase *the pod's targets* (§5.3, paper eq. 3): each predator's node of interest
    among the prey it sees, its range and bearing measured, its estimate ``w_l`` by LMS
    (a new node starts at its measurement) and its velocity ``v_w``; the held-noise
    count after them."""
    pod, npod, xp, x = old.pod, new.pod, old.vehicles.pos[b, N:], old.vehicles.pos[b, :N]
    nu_p = estimation.gain(p.predators_nu, p.sim_dt)
    for q in range(P):
        tgt = pm.select_target(npod.mode[b, q], npod.trap[b, q], seen.vptr[q],
                               seen.vptr[q + 1], seen.vn, seen.dg, seen.dd)
        npod.target[b, q] = tgt
        ox, oy = pod.wp[b, q, 0], pod.wp[b, q, 1]
        if tgt < 0:
            npod.wp[b, q, 0], npod.wp[b, q, 1] = ox, oy
            npod.vw[b, q, 0], npod.vw[b, q, 1] = 0.0, 0.0
            continue
        e_d, e_ux, e_uy = _held(window, m_h, estimation.TARGET, N, P, q, tgt,
                                noise.buf[noise.dist + q], noise.buf[noise.unit + 2 * q],
                                noise.buf[noise.unit + 2 * q + 1])
        m_h += 1
        d, ux, uy = estimation.measure_target(xp[q, 0], xp[q, 1], x[tgt, 0], x[tgt, 1],
                                              p.predators_sigma_d, p.predators_sigma_u,
                                              e_d, e_ux, e_uy)
        if tgt != pod.target[b, q]:  # a new node of interest: start at its measurement
            nx, ny = xp[q, 0] + d * ux, xp[q, 1] + d * uy
            npod.vw[b, q, 0], npod.vw[b, q, 1] = 0.0, 0.0
        else:
            nx, ny = estimation.node_of_interest(p.predators_estimator, ox, oy, xp[q, 0],
                                                 xp[q, 1], d, ux, uy, nu_p)
            npod.vw[b, q, 0], npod.vw[b, q, 1] = estimation.smooth_rate(
                pod.vw[b, q, 0], pod.vw[b, q, 1], nx - ox, ny - oy, p.sim_dt,
                p.predators_tau_vw)
        npod.wp[b, q, 0], npod.wp[b, q, 1] = nx, ny
    return m_h


@phase
def _hunt_edge(p):
    # half the width of the square the pod hunts in (predators.hunt_edge)
    return pm.hunt_edge(p.sim_arena, p.predators_v_max, p.vehicle_omega_max,
                        p.sim_mode == dynamics.UNICYCLE)


@phase
def _escaped(b, N, old):
    # the positions of the escaped prey alive (the survivors), which the pod keeps clear of
    sch, x = old.school, old.vehicles.pos[b]
    m = 0
    for k in range(N):
        m += sch.alive[b, k] and sch.escaped[b, k]
    out, m = np.empty((m, 2)), 0
    for k in range(N):
        if sch.alive[b, k] and sch.escaped[b, k]:
            out[m, 0], out[m, 1] = x[k, 0], x[k, 1]
            m += 1
    return out


@phase
def _paper_pod_velocities(b, p, N, P, old, new, graph, seen, paper):
    # the desired velocity of each predator of paper by the paper's Table I, with the
    # pod's spacing
    xp, npod, home = old.vehicles.pos[b, N:], new.pod, old.pod.home[b]
    xgn, mode, heard, vs, wp, vw, c2 = npod.xg[b], npod.mode[b], npod.heard[b], npod.vs[b], \
        npod.wp[b], npod.vw[b], npod.c2[b]
    pptr, pidx, pdist = graph.pptr, graph.pidx, graph.pdist
    ringed, everyone = mode == pm.S1, np.ones(P, dtype=np.bool_)
    v_chase = dynamics.command_max(p.vehicle_u1_margin, p.predators_v_max)
    safe, edge = _escaped(b, N, old), _hunt_edge(p)
    waited = _waited(p, old.clock.t[b], npod.t_entered[b], npod.rr[b])
    r_school, r1, r2, _ = _pod_radii(p, P, seen)
    out = np.empty((P, 2))
    for q in range(P):
        if not paper[q]:
            continue
        nw = mode[q]
        rm = pm.room(xgn[q, 0], xgn[q, 1], xp[q, 0], xp[q, 1], edge)
        r = pm.ring_radius(npod.tight[b], pm.in_open_water(r2[q], xgn[q, 0], xgn[q, 1], edge),
                           waited, r1[q], r2[q], rm, r_school[q] + 0.5 * p.prey_r_d)
        orbit = min(r, rm)
        arc = pm.slot_arc(q, ringed, heard[q], xgn[q, 0], xgn[q, 1], orbit) \
            if nw == pm.S1 else 0.0
        vdx, vdy = pm.desired_direction(
            nw, xp[q, 0], xp[q, 1], xgn[q, 0], xgn[q, 1], vs[q, 0], vs[q, 1], wp[q, 0],
            wp[q, 1], vw[q, 0], vw[q, 1], home[q, 0], home[q, 1], c2[q], arc,
            ringed.sum() < 2, orbit, p.predators_k_rad, p.predators_k_slot,
            p.predators_t_lead, v_chase, p.predators_r3, p.predators_c3_rule,
            p.predators_t_intercept)
        tx, ty, sx, sy = spacing_separation(q, xp, pptr, pidx, pdist, everyone,
                                            p.predators_r_p, p.predators_r_p,
                                            p.predators_r_sep)
        cx, cy = clearance(xp[q, 0], xp[q, 1], safe, p.predators_r_sep)
        sx, sy = sx + cx, sy + cy
        out[q, 0], out[q, 1] = pm.velocity(
            vdx, vdy, tx, ty, sx, sy, nw == pm.RETURN, p.predators_lambda_,
            p.predators_gamma, p.predators_gamma_sep, p.predators_v_max)
    return out


@phase
def pod_behaviour(b, p, world, N, P, old, new, graph, seen):
    """Phase *the pod's behaviour* (§5.1, §5.4; a plug-in strategy in S0, docs/model.md
    §10): each predator's desired velocity, round the obstacles, into
    ``new.vehicles.vel_cmd``."""
    xp, ref, v = old.vehicles.pos[b, N:], old.vehicles.ref[b, N:], new.vehicles.vel_cmd[b, N:]
    mode, detour, detour_new = new.pod.mode[b], old.vehicles.detour[b, N:], \
        new.vehicles.detour[b, N:]
    plugin, obstacles = np.empty(P, dtype=np.bool_), ob.count(world) > 0
    edge = _hunt_edge(p)
    for q in range(P):
        plugin[q] = p.predators_strategy != hu.PAPER and mode[q] == pm.S0
    paper = _paper_pod_velocities(b, p, N, P, old, new, graph, seen, ~plugin)
    for q in range(P):
        vx, vy = paper[q, 0], paper[q, 1]
        if plugin[q]:
            vx, vy = hu.velocity(p, q, xp, graph.pdist[q * P:(q + 1) * P], seen.vn,
                                 seen.vptr[q], seen.vptr[q + 1], new.pod.xm[b],
                                 old.vehicles.vel[b, :N], new.pod.xg[b, q, 0],
                                 new.pod.xg[b, q, 1])
        elif mode[q] != pm.RETURN:  # by the nearer to the wall of it and its leader
            wx = ref[q, 0] if abs(ref[q, 0]) > abs(xp[q, 0]) else xp[q, 0]
            wy = ref[q, 1] if abs(ref[q, 1]) > abs(xp[q, 1]) else xp[q, 1]
            vx, vy = pm.inside(wx, wy, vx, vy, edge, p.predators_wall)
        v[q, 0], v[q, 1], detour_new[q] = vx, vy, 0.0
        if obstacles:  # as in school_behaviour
            v[q, 0], v[q, 1], detour_new[q] = ob.avoid(
                world, xp[q, 0], xp[q, 1], vx, vy, detour[q], p.world_r_avoid,
                p.world_k_avoid, p.predators_v_max)


@phase
def command_limits(b, p, N, P, new):
    """Phase *commands*: every desired velocity held to the navigation's speed limit
    ``v_max / u1_margin`` (:func:`~baitball.models.dynamics.command_max`), so that the
    tracking law has its headroom below the vehicle's limit ``v_max``."""
    v, margin = new.vehicles.vel_cmd[b], p.vehicle_u1_margin
    for i in range(N + P):
        v_max = dynamics.command_max(margin, p.prey_v_max if i < N else p.predators_v_max)
        v[i, 0], v[i, 1] = clip(v[i, 0], v[i, 1], v_max)


@phase
def food_motion(b, p, world, old, new, noise):
    """Phase *the food moves* (docs/model.md §7): where it is at the end of the step."""
    walk = p.food_motion_kind == fd.RANDOM_WALK
    rw0 = noise.buf[noise.walk] if walk else 0.0
    rw1 = noise.buf[noise.walk + 1] if walk else 0.0
    new.food.food[b, 0], new.food.food[b, 1] = fd.moved(
        p, world, old.food.food[b, 0], old.food.food[b, 1], old.clock.t[b] + p.sim_dt, rw0,
        rw1)


@njit(cache=True)
def decide_episode(b, p, world, N, P, old, new, lists, noise):
    """Sense, estimate and behave for episode ``b``: the behaviours' memory and every
    vehicle's desired velocity (``new.vehicles.vel_cmd``) into ``new``, the food's next
    position into ``new.food``.

    ``lists``: the neighbour lists (:data:`Lists`), without the pairs an obstacle hides
    (:func:`occludes`); ``noise``: the step's normals (:func:`draws`). A measurement's
    noise is the step's normals only when its pair has none held from the window
    (``sim.noise_hold``; :func:`~baitball.models.estimation.held_noise`): the draws are
    the same at every step, and with windows of one step so are the results.
    """
    play = who_plays(b, p, N, P, old)
    window = held_window(b, p, old, new)
    ring = _ring_slot(old.clock.t[b], p.sim_dt, history(p))
    heard, m_h = school_estimates(b, p, N, P, old, new, lists, play, noise, window, ring, 0)
    threats, m_h = alarms(b, p, N, P, old, new, lists, heard, play, noise, window, m_h)
    school_behaviour(b, p, world, N, old, new, lists, play, threats, noise)
    seen, graph, m_h = pod_estimates(b, p, world, N, P, old, new, lists, noise, window,
                                     ring, m_h)
    if p.predators_strategy == hu.PAPER:
        pod_machine(b, p, N, P, old, new, play, seen, noise)
    else:
        plugin_machine(b, P, old, new, play, seen)
    m_h = pod_targets(b, p, N, P, old, new, seen, noise, window, m_h)
    _close_window(new.held.held_key[b], window.nz, m_h if window.keep else 0)
    pod_behaviour(b, p, world, N, P, old, new, graph, seen)
    command_limits(b, p, N, P, new)
    food_motion(b, p, world, old, new, noise)


# --- advance: motion, kills, events (§2, §4.7) -----------------------------------------

#: The commands of the step: the desired velocities ``v`` of every vehicle, and raw
#: unicycle inputs ``u`` for the vehicles of ``raw_mask`` (``has_raw``).
Commands = _named("Commands", ("v", "raw_mask", "u", "has_raw"))


@phase
def kill_candidates(b, p, N, P, use_cells, old, active):
    """Phase *kills* (the search): the prey in play within reach of each predator over
    the step (:data:`Reach`), ascending, at distance inf until the motion measures it."""
    x0, xp = old.vehicles.pos[b, :N], old.vehicles.pos[b, N:]
    reach = p.sim_dt * (p.prey_v_max + p.predators_v_max)  # no vehicle flies faster
    g = make_grid(use_cells, x0, active, neighbour_radius(p))
    buf, cptr = np.empty(N, dtype=np.int64), np.zeros(P + 1, dtype=np.int64)
    cn = np.empty(16, dtype=np.int64)
    rad = p.prey_r_kill + reach * 1.000001 + 1e-9
    m = 0
    # without cells every predator's candidates are all the active prey: listed once
    n_all = 0 if use_cells else candidates(use_cells, active, g, x0, 0.0, 0.0, rad, buf)
    for q in range(P):
        cnt = n_all
        if use_cells:
            cnt = candidates(use_cells, active, g, x0, xp[q, 0], xp[q, 1], rad, buf)
            sort_small(buf[:cnt])
        if m + cnt > cn.shape[0]:
            cn = _grown(cn[:m], 2 * (m + cnt))
        for j in range(cnt):
            n = buf[j]
            dx, dy = xp[q, 0] - x0[n, 0], xp[q, 1] - x0[n, 1]
            if not use_cells or math.sqrt(dx * dx + dy * dy) <= rad:
                cn[m] = n
                m += 1
        cptr[q + 1] = m
    return Reach(cptr, cn, np.full(max(m, 1), np.inf))


#: The pairs the brake watches over a step (:func:`brake_watch`): row ``i`` of the CSR
#: ``ptr, idx`` lists the vehicles vehicle ``i`` brakes for; ``walled[i]``, whether it
#: brakes for the arena's edges too (a predator of the paper's pod, hunting);
#: ``t_brake``, the brake time over the step's motion steps (at least two of them).
Watch = _named("Watch", ("ptr", "idx", "walled", "t_brake"))


@phase
def brake_watch(b, p, N, P, use_cells, old, new, movable, h):
    """Phase *motion* (the brake's search, docs/model.md §2, "No collisions"): for each
    living prey the other living prey; for each predator that hunts (``new``: the
    decided states) the other predators and the escaped prey alive, and for one going
    home every living prey (the hunt is over: the prey in play are survivors, not
    kills); those the brake can bind on over the step (within its group's clearance,
    plus what it flies in the brake time, plus what both fly in the step). The
    predators of the paper's pod in S0-S3 brake for the arena's edges too (§5.1).
    Motion steps of ``h``."""
    x, sch = old.vehicles.pos[b], old.school
    step = p.sim_dt * (p.prey_v_max + p.predators_v_max)
    t_b = max(p.vehicle_t_brake, 2.0 * h)  # dynamics.brake: at least two motion steps
    rk = dynamics.brake_reach(p.prey_clearance, t_b, p.prey_v_max) + step
    rq = dynamics.brake_reach(p.predators_clearance, t_b, p.predators_v_max) + step
    pptr, pidx, _ = prey_pairs(use_cells, make_grid(use_cells, x[:N], movable[:N], rk),
                               x[:N], movable[:N], rk)
    # what a predator brakes for: hunting, the pod and the escaped prey; going home,
    # every living prey
    home = [k for k in range(N) if sch.alive[b, k]]
    hunter = [N + q for q in range(P)] + [k for k in home if sch.escaped[b, k]]
    ptr = np.zeros(N + P + 1, dtype=np.int64)
    idx = np.empty(pptr[N] + P * max(len(hunter), len(home)), dtype=np.int64)
    m = 0
    for k in range(N):
        for j in range(pptr[k], pptr[k + 1]):
            if pidx[j] != k:  # itself left out
                idx[m] = pidx[j]
                m += 1
        ptr[k + 1] = m
    for q in range(N, N + P):
        for j in (hunter if new.pod.mode[b, q - N] != pm.RETURN else home):
            if j != q and norm(x[j, 0] - x[q, 0], x[j, 1] - x[q, 1]) <= rq:
                idx[m] = j
                m += 1
        ptr[q + 1] = m
    walled = np.zeros(N + P, dtype=np.bool_)
    for q in range(P):
        walled[N + q] = p.predators_strategy == hu.PAPER and new.pod.mode[b, q] != pm.RETURN
    return Watch(ptr, idx[:m], walled, t_b)


@njit(cache=True)
def _braked(p, N, i, u1, pose, watch):
    # vehicle i's forward input held by the brake for each vehicle it watches
    c, t_b = (p.prey_clearance if i < N else p.predators_clearance), watch.t_brake
    for j in range(watch.ptr[i], watch.ptr[i + 1]):
        o = watch.idx[j]
        u1 = dynamics.brake(u1, pose[i, 0], pose[i, 1], pose[i, 2], pose[o, 0], pose[o, 1],
                            c, t_b)
    if watch.walled[i]:
        u1 = dynamics.wall_brake(u1, pose[i, 0], pose[i, 1], pose[i, 2], p.sim_arena, t_b)
    return u1


@njit(cache=True)
def _closest(b, N, P, a, a_next, c, c_next, reach):
    # each candidate pair's least distance along the segments from a to a_next (prey)
    # and from c to c_next (predators), into reach.kd
    for q in range(P):
        for j in range(reach.cptr[q], reach.cptr[q + 1]):
            n = reach.cn[j]
            d = segment_distance(a[n, 0], a[n, 1], a_next[n, 0], a_next[n, 1], c[N + q, 0],
                                 c[N + q, 1], c_next[N + q, 0], c_next[N + q, 1])
            reach.kd[j] = min(reach.kd[j], d)


@phase
def move_point_mass(b, p, world, N, P, old, new, cmd, reach, watch):
    """Phase *motion*, point mass: ``x <- x + dt v`` sliding along any obstacle, ``v``
    the command held by the brake (:func:`brake_watch`), the heading that of ``v`` (held
    below ``v_eps``); the reference is the vehicle."""
    ov, nv, dt, obstacles = old.vehicles, new.vehicles, p.sim_dt, ob.count(world) > 0
    pose = np.empty((N + P, 3))
    for i in range(N + P):
        pose[i, 0], pose[i, 1] = ov.pos[b, i, 0], ov.pos[b, i, 1]
        pose[i, 2] = math.atan2(cmd.v[b, i, 1], cmd.v[b, i, 0])
    for i in range(N + P):
        vx, vy = cmd.v[b, i, 0], cmd.v[b, i, 1]
        u1 = norm(vx, vy)
        if u1 > 0.0:  # a point mass flies along its command: the brake scales it
            f = _braked(p, N, i, u1, pose, watch) / u1
            vx, vy = f * vx, f * vy
        nv.pos[b, i, 0], nv.pos[b, i, 1] = ov.pos[b, i, 0] + dt * vx, ov.pos[b, i, 1] + dt * vy
        if obstacles:  # as in school_behaviour (without, slide returns the end)
            nv.pos[b, i, 0], nv.pos[b, i, 1] = ob.slide(
                world, ov.pos[b, i, 0], ov.pos[b, i, 1], nv.pos[b, i, 0], nv.pos[b, i, 1],
                p.world_skin)
        nv.err_pos[b, i], nv.err_head[b, i] = 0.0, 0.0
        nv.track_sq[b, i, 0], nv.track_sq[b, i, 1] = ov.track_sq[b, i, 0], ov.track_sq[b, i, 1]
        nv.track_n[b, i] = ov.track_n[b, i]
        th = math.atan2(vy, vx) if norm(vx, vy) > p.sim_v_eps else ov.theta[b, i]
        nv.theta[b, i] = th
        nv.ref[b, i, 0], nv.ref[b, i, 1] = nv.pos[b, i, 0], nv.pos[b, i, 1]
        nv.ref[b, i, 2], nv.ref[b, i, 3] = th, 0.0
    _closest(b, N, P, ov.pos[b], nv.pos[b], ov.pos[b], nv.pos[b], reach)


@njit(cache=True)
def _gains(p, kind):
    # the gains of tracking law kind
    if kind == control.PAPER:
        g = p.controller_paper_k1, p.controller_paper_k2, p.controller_paper_eps
    elif kind == control.KANAYAMA:
        g = p.controller_kanayama_kx, p.controller_kanayama_ky, p.controller_kanayama_kth
    else:
        g = (p.controller_jiang_nijmeijer_c1, p.controller_jiang_nijmeijer_gamma,
             p.controller_jiang_nijmeijer_c2)
    return g


@phase
def _references(b, p, N, P, old, cmd, movable):
    # each vehicle's pose, command and reference for the whole step: the command's
    # heading and its smoothed turn rate (MODEL.md §2 REVISED)
    M, ov = N + P, old.vehicles
    cur, rf = np.empty((M, 3)), np.empty((M, 4))
    vx, vy, vd = np.empty(M), np.empty(M), np.empty(M)
    for i in range(M):
        cur[i, 0], cur[i, 1], cur[i, 2] = ov.pos[b, i, 0], ov.pos[b, i, 1], ov.theta[b, i]
        vx[i], vy[i] = (cmd.v[b, i, 0], cmd.v[b, i, 1]) if movable[i] else (0.0, 0.0)
        vd[i] = norm(vx[i], vy[i])
        th_prev = ov.ref[b, i, 2]
        th_d = control.command_heading(vd[i], math.atan2(vy[i], vx[i]), th_prev, p.sim_v_eps)
        rf[i, 0], rf[i, 1], rf[i, 2] = ov.ref[b, i, 0], ov.ref[b, i, 1], th_d
        rf[i, 3] = control.command_rate(ov.ref[b, i, 3], th_d, th_prev, p.sim_dt,
                                        p.vehicle_tau_omega)
    return cur, rf, vx, vy, vd


@phase
def _substep(b, p, world, N, M, cur, nxt, rf, vx, vy, vd, h, cmd, movable, sq, watch):
    # every vehicle over one sub-step: its law's inputs (or the raw ones), saturated,
    # held by the brake and integrated, sliding along any obstacle; its leader moves with
    # the command, on a leash. The squared tracking errors added to sq
    raw_mask, raw_u, obstacles = cmd.raw_mask, cmd.u, ob.count(world) > 0
    for i in range(M):
        prey = i < N
        kind = p.controller_kind if prey or p.controller_kind_predators < 0 \
            else p.controller_kind_predators
        g = _gains(p, kind)
        x_e, y_e, th_e = control.tracking_error(cur[i, 0], cur[i, 1], cur[i, 2], rf[i, 0],
                                                rf[i, 1], rf[i, 2])
        u1, u2 = control.law(kind, g[0], g[1], g[2], x_e, y_e, th_e, vd[i], rf[i, 3])
        raw = cmd.has_raw and raw_mask[b, i]
        if raw:
            u1, u2 = raw_u[b, i, 0], raw_u[b, i, 1]
        u1, u2 = dynamics.saturate(u1, u2, p.prey_v_max if prey else p.predators_v_max,
                                   p.vehicle_omega_max)
        u1 = _braked(p, N, i, u1, cur, watch)
        if not movable[i]:
            u1, u2 = 0.0, 0.0
        nxt[i, 0], nxt[i, 1], nxt[i, 2] = dynamics.integrate(
            p.vehicle_integrator, cur[i, 0], cur[i, 1], cur[i, 2], u1, u2, h)
        if movable[i] and obstacles:  # as in school_behaviour
            nxt[i, 0], nxt[i, 1] = ob.slide(world, cur[i, 0], cur[i, 1], nxt[i, 0], nxt[i, 1],
                                            p.world_skin)
        if raw:  # under raw inputs the reference rides on the vehicle
            rf[i, 0], rf[i, 1], rf[i, 2], rf[i, 3] = nxt[i, 0], nxt[i, 1], nxt[i, 2], u2
        else:  # the leader moves with the command (x_r' = v), on a leash
            rf[i, 0], rf[i, 1] = control.leash(rf[i, 0] + h * vx[i], rf[i, 1] + h * vy[i],
                                               nxt[i, 0], nxt[i, 1], p.vehicle_lead_max)
        if movable[i]:
            sq[i, 0] += x_e * x_e + y_e * y_e
            sq[i, 1] += th_e * th_e


@phase
def move_unicycles(b, p, world, N, P, old, new, cmd, reach, movable, watch):
    """Phase *motion*, unicycles (MODEL.md §2 REVISED): over sub-steps of at most
    ``vehicle.h`` seconds each vehicle's reference, a virtual leader, moves with the
    command ``v`` at its heading ``theta_d``, fed forward with the command's smoothed turn
    rate ``omega_d``, held within ``lead_max`` of its vehicle; the vehicle tracks it by
    its group's law, the inputs saturated, held by the brake (:func:`brake_watch`) and
    integrated. The kill candidates' distances are measured along each sub-step's
    segments."""
    M, ov, nv = N + P, old.vehicles, new.vehicles
    nsub = dynamics.substeps(p.sim_dt, p.vehicle_h)
    h = p.sim_dt / nsub
    cur, rf, vx, vy, vd = _references(b, p, N, P, old, cmd, movable)
    nxt, sq = np.empty((M, 3)), np.zeros((M, 2))
    for _ in range(nsub):
        _substep(b, p, world, N, M, cur, nxt, rf, vx, vy, vd, h, cmd, movable, sq, watch)
        _closest(b, N, P, cur, nxt, cur, nxt, reach)
        cur, nxt = nxt, cur
    for i in range(M):
        nv.pos[b, i, 0], nv.pos[b, i, 1], nv.theta[b, i] = cur[i, 0], cur[i, 1], cur[i, 2]
        for c in range(4):
            nv.ref[b, i, c] = rf[i, c]
        nv.err_pos[b, i] = math.sqrt(sq[i, 0] / nsub)
        nv.err_head[b, i] = math.sqrt(sq[i, 1] / nsub)
        nv.track_sq[b, i, 0] = ov.track_sq[b, i, 0] + sq[i, 0]
        nv.track_sq[b, i, 1] = ov.track_sq[b, i, 1] + sq[i, 1]
        nv.track_n[b, i] = ov.track_n[b, i] + (float(nsub) if movable[i] else 0.0)


@phase
def kills(b, p, world, N, P, old, new, reach, active):
    """Phase *kills* (§4.7): a prey in play is killed by the predator that came nearest
    along the step within ``r_kill`` (the first on ties), never through an obstacle."""
    nv, ns, os_ = new.vehicles.pos[b], new.school, old.school
    if ob.count(world) > 0:
        for q in range(P):
            for j in range(reach.cptr[q], reach.cptr[q + 1]):
                n = reach.cn[j]
                if reach.kd[j] <= p.prey_r_kill and ob.blocked(
                        world, nv[n, 0], nv[n, 1], nv[N + q, 0], nv[N + q, 1]):
                    reach.kd[j] = np.inf
    best, who = np.full(N, np.inf), np.zeros(N, dtype=np.int64)
    events.first_kills(reach.cptr, reach.cn, reach.kd, best, who)
    new.pod.kills[b, :] = 0
    tn = events.clock(old.clock.steps[b] + 1, p.sim_dt)
    for k in range(N):
        dead = events.killed(active[k], best[k], p.prey_r_kill)
        ns.alive[b, k] = os_.alive[b, k] and not dead
        ns.kill_time[b, k] = tn if dead else os_.kill_time[b, k]
        ns.killer[b, k] = who[k] if dead else os_.killer[b, k]
        if dead:
            new.pod.kills[b, who[k]] += 1


@phase
def episode_events(b, p, N, P, old, new):
    """Phase *events* (§4.7): escapes (a prey alive outside the arena), the clock, the
    end (:func:`~baitball.models.events.end_reason`), the achieved velocities."""
    ns, os_, nv, dt = new.school, old.school, new.vehicles, p.sim_dt
    tn = events.clock(old.clock.steps[b] + 1, dt)
    any_active, food_ok, n_alive = False, True, 0
    for k in range(N):
        n_alive += ns.alive[b, k]
    reach = events.food_reach(n_alive, p.prey_r, p.sim_food_tol)
    for k in range(N):
        al = ns.alive[b, k]
        now = al and not os_.escaped[b, k] and events.outside(nv.pos[b, k, 0],
                                                              nv.pos[b, k, 1], p.sim_arena)
        ns.escaped[b, k] = os_.escaped[b, k] or now
        ns.escape_time[b, k] = tn if now else os_.escape_time[b, k]
        any_active = any_active or events.in_play(al, ns.escaped[b, k])
        food_ok = food_ok and (not al or events.at(nv.pos[b, k, 0], nv.pos[b, k, 1],
                                                   new.food.food[b, 0], new.food.food[b, 1],
                                                   reach))
    home_ok = True
    for q in range(P):
        home_ok = home_ok and events.at(nv.pos[b, N + q, 0], nv.pos[b, N + q, 1],
                                        old.pod.home[b, q, 0], old.pod.home[b, q, 1],
                                        p.sim_home_tol)
    clock = new.clock
    clock.end_reason[b] = events.end_reason(events.hunt_on(any_active, tn,
                                                           p.predators_t_hunt),
                                            home_ok, food_ok, tn, p.sim_t_max)
    clock.done[b] = clock.end_reason[b] != events.RUNNING
    clock.t[b], clock.steps[b] = tn, old.clock.steps[b] + 1
    for i in range(N + P):
        for c in range(2):
            nv.vel[b, i, c] = (nv.pos[b, i, c] - old.vehicles.pos[b, i, c]) / dt


@njit(cache=True)
def advance_episode(b, p, world, N, P, unicycle, use_cells, old, new, cmd):
    """Move every vehicle of episode ``b`` by its command (:data:`Commands`) and apply
    the events, into ``new``.

    ``world``: no move enters an obstacle, every one slides along its surface
    (:func:`~baitball.models.obstacles.slide`), and no predator kills through one.
    ``new.food``: where the food is at the end of the step (decided).
    """
    active = np.empty(N, dtype=np.bool_)
    movable = np.ones(N + P, dtype=np.bool_)  # dead prey stay put
    for k in range(N):
        active[k] = events.in_play(old.school.alive[b, k], old.school.escaped[b, k])
        movable[k] = old.school.alive[b, k]
    reach = kill_candidates(b, p, N, P, use_cells, old, active)
    h = p.sim_dt / dynamics.substeps(p.sim_dt, p.vehicle_h) if unicycle else p.sim_dt
    watch = brake_watch(b, p, N, P, use_cells, old, new, movable, h)
    if unicycle:
        move_unicycles(b, p, world, N, P, old, new, cmd, reach, movable, watch)
    else:
        move_point_mass(b, p, world, N, P, old, new, cmd, reach, watch)
    kills(b, p, world, N, P, old, new, reach, active)
    episode_events(b, p, N, P, old, new)
    for i in range(N + P):
        new.vehicles.vel_cmd[b, i, 0] = cmd.v[b, i, 0]
        new.vehicles.vel_cmd[b, i, 1] = cmd.v[b, i, 1]
