"""The stepping kernel: one navigation step of one episode, composed of the behaviours.

``decide_episode`` is MODEL.md's order: sense (the neighbour lists, found by
:mod:`.neighbours`), estimate (ATC of the food and the school's velocity, the one-hop
alarm, ATC of x^g), behave (the prey's rules, the pod's state machine, the node of
interest, Table I's desired velocities); ``advance_episode`` moves every vehicle
(reference, tracking law, unicycle, or the point mass) and applies the events (kills,
escapes, the end). Every rule is a function of :mod:`baitball.models`; this module only
loops over agents, lays out the noise and the memory, and reads the parameters from the
configuration's record (:mod:`.params`). The batch loops are in :mod:`.batch`.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from ..models import (control, dynamics, estimation, events, food as fd, hunting as hu,
                      links as lk, obstacles as ob, predators as pm, prey as pr,
                      schooling as sc)
from ..models.spacing import spacing_separation
from ..models.vec import TINY, norm, segment_distance, sort_small

from .neighbours import candidates, make_grid, structures


@njit(cache=True)
def neighbour_radius(p):
    """Prey pairs are listed within ``max(r_c, r)``: the network and the spacing."""
    return max(p.prey_r_c, p.prey_r)


@njit(cache=True)
def _gains(p, kind):
    if kind == control.PAPER:
        g = p.controller_paper_k1, p.controller_paper_k2, p.controller_paper_eps
    elif kind == control.KANAYAMA:
        g = p.controller_kanayama_kx, p.controller_kanayama_ky, p.controller_kanayama_kth
    else:
        g = (p.controller_jiang_nijmeijer_c1, p.controller_jiang_nijmeijer_gamma,
             p.controller_jiang_nijmeijer_c2)
    return g


@njit(cache=True)
def occludes(p, world):
    """Do the world's obstacles block sight and links (``world.occlusion``; unset: when
    there are obstacles)?"""
    return p.world_occlusion != 0 and ob.count(world) > 0


@njit(cache=True)
def link_draws(p, N, P, n_links):
    """Normals the imperfect links draw in a step (:mod:`baitball.models.links`): per
    entry of the prey's neighbour lists (``n_links``) and per ordered pair of predators,
    those of one link; one per node for its bursts."""
    n = n_links * lk.draws_per_link(p.prey_links_loss, p.prey_links_burst,
                                    p.prey_links_delay_random, p.prey_links_delay)
    n += P * P * lk.draws_per_link(p.predators_links_loss, p.predators_links_burst,
                                   p.predators_links_delay_random, p.predators_links_delay)
    return n + (N if p.prey_links_burst else 0) + (P if p.predators_links_burst else 0)


@njit(cache=True)
def history(p):
    """Steps of messages the networks keep (the longest delay, and the current one)."""
    return max(p.prey_links_delay, p.predators_links_delay) + 1


@njit(cache=True)
def noise_size(p, N, P, sflag, n_links):
    """Normals one episode draws in a step: 2 per prey (food), 4 per predator (distance,
    direction, coin), 2 per detection of a predator by a prey and 2 per prey seen by a
    predator (``sflag`` of :func:`~.neighbours.sense`), 2 for a random-walk food, and
    those of the imperfect links (:func:`link_draws`; ``n_links`` entries in the prey's
    neighbour lists)."""
    n = 2 * N + 4 * P + (2 if p.food_motion_kind == fd.RANDOM_WALK else 0)
    n += link_draws(p, N, P, n_links)
    for f in sflag:
        if f & 1:
            n += 2
        if f & 2:
            n += 2
    return n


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
def _messages(p, b, noise, o, ptr, idx, n, first, psi, extra, bad, o_bad, o_msg, slot,
              age_max, arrived, age, loss, burst, burst_s, bad_share, delay, delay_random):
    """One network's messages of the step (:mod:`baitball.models.links`): each node's
    ``psi`` (and ``extra``: the school velocity's psi, or the sender's position) into
    the history ``o_msg[b, slot, first + i]``, each receiver's burst state, and for each
    list entry whether its message arrived and how old it is. ``o``: the offset of the
    network's draws in ``noise``; returns the offset after them."""
    for i in range(n):
        o_msg[b, slot, first + i, 0], o_msg[b, slot, first + i, 1] = psi[i, 0], psi[i, 1]
        o_msg[b, slot, first + i, 2], o_msg[b, slot, first + i, 3] = extra[i, 0], extra[i, 1]
    per = lk.draws_per_link(loss, burst, delay_random, delay)
    o_burst = o + per * idx.shape[0]
    if burst:
        for i in range(n):
            o_bad[b, first + i] = lk.burst_step(bad[b, first + i], noise[o_burst + i], burst_s,
                                                bad_share, p.sim_dt)
    for k in range(n):
        for q in range(ptr[k], ptr[k + 1]):
            zl = noise[o + per * q] if loss > 0.0 else 0.0
            zd = noise[o + per * q + per - 1] if per > 0 else 0.0
            if idx[q] == k:
                arrived[q], age[q] = True, 0
            else:
                arrived[q], age[q] = lk.message(loss, delay, delay_random, zl, zd,
                                                o_bad[b, first + k], age_max)
    return o_burst + (n if burst else 0)


@njit(cache=True)
def _clear_after(keys, vals, m):
    # a list's free entries after its m first, cleared (keys -1)
    for i in range(m, keys.shape[0]):
        keys[i] = -1
        for c in range(vals.shape[1]):
            vals[i, c] = 0.0


@njit(cache=True)
def held_room(N, P):
    """Entries of the held noise a step can fill (the fast backend's room): each prey's
    food, each predator's node of interest, every prey-predator pair's detection and
    sighting (``estimation.held_noise``)."""
    return N + P + 2 * N * P


@njit(cache=True)
def _heard_lists(ptr, idx, dist, arrived):
    # the neighbour lists of the entries whose message arrived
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


@njit(cache=True)
def decide_episode(b, p, world, noise, N, P, ptr, idx, pd_, sptr, sidx, sflag, n_det,
                   arrays):
    """Sense, estimate and behave for episode ``b``: the memory into ``o_*``, the desired
    velocity of every vehicle into ``o_v``, the food's next position into ``o_food``.

    ``world``: the obstacles and the food's path (:mod:`baitball.models.obstacles`); the
    neighbour lists come without the pairs an obstacle hides (:func:`occludes`).

    ``arrays`` is the batch's state and outputs as one tuple (``batch._decided``): passed
    whole, not spread into 39 arguments, it compiles in seconds less.

    The alarm memory is a list: entry ``k * P + q`` in ``al_key`` (ascending, -1 after the
    last) for prey ``k``'s knowledge of predator ``q``, its position and life beside it.
    ``noise`` holds the step's normals (:func:`noise_size`): the food measurements, the
    node-of-interest measurements and the coins, then one pair per detection of a
    predator by a prey and one per prey seen by a predator, in the lists' order, then
    the random-walk food's pair, then the links' (prey links by list entry, the prey's
    bursts, pod links by ordered pair, the pod's bursts). A measurement's noise is the
    step's normals only when its pair has none held from the window
    (``sim.noise_hold``; :func:`~baitball.models.estimation.held_noise`): the draws are
    the same at every step, and with windows of one step so are the results.
    """
    (pos, vel, alive, escaped, t, st_w, st_vg, al_pos, al_ttl, al_key, mode, t_entered, c2,
     target, trap, wp, vw, xg, home, kills, rr, attacks, vs, xm, food, detour, msg, bad,
     pod_heard, held_key, held, o_w, o_vg, o_al_pos, o_al_ttl, o_al_key, o_mode, o_t_entered,
     o_c2, o_target, o_trap, o_wp, o_vw, o_xg, o_rr, o_attacks, o_vs, o_xm, o_food, o_detour,
     o_msg, o_bad, o_heard, o_held_key, o_held, o_v, o_count) = arrays
    dt = p.sim_dt
    x = pos[b, :N]
    xp = pos[b, N:]
    n_links = idx.shape[0]  # entries of the prey's lists: the links' draws
    food_x, food_y = food[b, 0], food[b, 1]
    r_av, k_av = p.world_r_avoid, p.world_k_avoid
    act = np.empty(N, dtype=np.bool_)
    hunting = False
    for k in range(N):
        act[k] = alive[b, k] and not escaped[b, k]
        hunting = hunting or act[k]
    # during the hunt the network is the prey in the arena; afterwards, the survivors
    member = np.empty(N, dtype=np.bool_)
    for k in range(N):
        member[k] = act[k] if hunting else alive[b, k]
    o_wo, o_d, o_thr = 0, 2 * N, 2 * N + 4 * P
    o_u, o_tie = o_d + P, o_d + 3 * P
    nvis = 0
    for j in range(sidx.shape[0]):
        if sflag[j] & 1:
            nvis += 1
    o_meas = o_thr + 2 * n_det
    o_rw = o_meas + 2 * nvis
    o_lk = o_rw + (2 if p.food_motion_kind == fd.RANDOM_WALK else 0)  # the links' draws
    # the networks' messages: kept H steps (slot of this step), copied on
    H = history(p)
    slot = int(t[b] / dt + 0.5) % H
    age_max = int(t[b] / dt + 0.5)
    for j in range(H):
        for i in range(N + P):
            for c in range(4):
                o_msg[b, j, i, c] = msg[b, j, i, c]
    for i in range(N + P):
        o_bad[b, i] = bad[b, i]
    # the measurement noise held in its window (estimation.held_noise): the last step's
    # measurements (hk, hz), looked up only within a window, and this step's (nk, nz,
    # m_h entries), kept only if the next step is in this window too. It fills in
    # ascending key order: the food by prey, the detections by prey then predator, the
    # sightings by predator then prey (the sensing lists' order), the targets by predator
    win = estimation.noise_window(t[b], dt, p.sim_noise_hold)
    n_held = 0
    while n_held < held_key.shape[1] and held_key[b, n_held] >= 0:
        n_held += 1
    if n_held > 0 and held[b, 0, 3] != win:
        n_held = 0
    keep = estimation.noise_window(t[b] + dt, dt, p.sim_noise_hold) == win
    hk, hz = held_key[b, :n_held], held[b]
    nk, nz = o_held_key[b, :o_held_key.shape[1] if keep else 0], o_held[b]
    m_h = 0

    # --- prey: ATC of the food estimate w_k and the school velocity v^g (§4.1-4.3) ----
    r_c = p.prey_r_c
    a = np.empty(idx.shape[0])
    estimation.network_weights(p.prey_weights, member, ptr, idx, pd_, r_c, a)
    sqk = math.sqrt(p.prey_kappa)
    mu, nu = estimation.gain(p.prey_mu, dt), estimation.gain(p.prey_nu, dt)
    psi_w = np.empty((N, 2))
    psi_v = np.empty((N, 2))
    for k in range(N):
        wx, wy = st_w[b, k, 0], st_w[b, k, 1]
        if alive[b, k]:
            e0, e1, _ = estimation.held_noise(
                hk, hz, nk, nz, m_h, estimation.held_key(estimation.FOOD, N, P, k, 0), win,
                noise[o_wo + 2 * k], noise[o_wo + 2 * k + 1], 0.0)
            m_h += 1
            qx, qy = estimation.noisy_food(food_x, food_y, x[k, 0], x[k, 1], sqk, e0, e1)
            psi_w[k, 0], psi_w[k, 1] = estimation.adapt(wx, wy, qx, qy, mu)
        else:
            psi_w[k, 0], psi_w[k, 1] = wx, wy
        gx, gy = st_vg[b, k, 0], st_vg[b, k, 1]
        if member[k]:
            psi_v[k, 0], psi_v[k, 1] = estimation.adapt(gx, gy, vel[b, k, 0], vel[b, k, 1],
                                                        nu)
        else:
            psi_v[k, 0], psi_v[k, 1] = gx, gy
    lossy = lk.imperfect(p.prey_links_loss, p.prey_links_burst, p.prey_links_delay)
    arrived = np.ones(idx.shape[0] if lossy else 0, dtype=np.bool_)
    age = np.zeros(idx.shape[0] if lossy else 0, dtype=np.int64)
    if lossy:  # which messages arrive, how old (docs/model.md §9)
        o_lk = _messages(p, b, noise, o_lk, ptr, idx, N, 0, psi_w, psi_v, bad, o_bad, o_msg,
                         slot, age_max, arrived, age, p.prey_links_loss, p.prey_links_burst,
                         p.prey_links_burst_s, p.prey_links_bad_share, p.prey_links_delay,
                         p.prey_links_delay_random)
    for k in range(N):
        if not alive[b, k]:  # dead prey are in no list: a_kk = 1
            o_w[b, k, 0], o_w[b, k, 1] = psi_w[k, 0], psi_w[k, 1]
            o_vg[b, k, 0], o_vg[b, k, 1] = psi_v[k, 0], psi_v[k, 1]
        elif lossy:
            o_w[b, k, 0], o_w[b, k, 1] = lk.combine_heard(ptr, idx, a, arrived, age,
                                                          o_msg[b], slot, H, k, 0)
            o_vg[b, k, 0], o_vg[b, k, 1] = lk.combine_heard(ptr, idx, a, arrived, age,
                                                            o_msg[b], slot, H, k, 2)
        else:
            o_w[b, k, 0], o_w[b, k, 1] = estimation.combine(ptr, idx, a, psi_w, k)
            o_vg[b, k, 0], o_vg[b, k, 1] = estimation.combine(ptr, idx, a, psi_v, k)
    # the alarm goes over the links that carried a message
    hptr, hidx, hpd = _heard_lists(ptr, idx, pd_, arrived) if lossy else (ptr, idx, pd_)

    # --- prey: threats with a one-hop alarm (§4.6) ------------------------------------
    # detections by prey: CSR by l of the predators it detects, ascending
    dptr = np.zeros(N + 1, dtype=np.int64)
    for j in range(sidx.shape[0]):
        if sflag[j] & 2:
            dptr[sidx[j] + 1] += 1
    for k in range(N):
        dptr[k + 1] += dptr[k]
    dfill = dptr[:-1].copy()
    dp = np.empty(max(n_det, 1), dtype=np.int64)
    for q in range(P):
        for j in range(sptr[q], sptr[q + 1]):
            if sflag[j] & 2:
                l = sidx[j]
                dp[dfill[l]] = q
                dfill[l] += 1
    thr = np.empty((max(n_det, 1), 2))  # the noise of each detection, in dp's order
    for l in range(N):
        for jd in range(dptr[l], dptr[l + 1]):
            thr[jd, 0], thr[jd, 1], _ = estimation.held_noise(
                hk, hz, nk, nz, m_h, estimation.held_key(estimation.THREAT, N, P, l, dp[jd]),
                win, noise[o_thr + 2 * jd], noise[o_thr + 2 * jd + 1], 0.0)
            m_h += 1
    sig_p, t_alarm = p.prey_sigma_p, p.prey_t_alarm
    best = np.full(P, np.inf)
    src = np.full(P, -1, dtype=np.int64)
    heard = np.empty(P, dtype=np.int64)
    # the live threats of each prey: (predator, known position), ascending predator
    tptr = np.zeros(N + 1, dtype=np.int64)
    cap = 16
    tp = np.empty(cap, dtype=np.int64)
    txy = np.empty((cap, 2))
    m = 0
    n_new = 0
    kptr = np.zeros(N + 1, dtype=np.int64)  # old list entries of each prey
    n_old = 0
    while n_old < al_key.shape[1] and al_key[b, n_old] >= 0:
        kptr[al_key[b, n_old] // P + 1] += 1
        n_old += 1
    for k in range(N):
        kptr[k + 1] += kptr[k]
    for k in range(N):
        nh = pr.alarm_sources(k, member, hptr, hidx, hpd, r_c, dptr, dp, best, src, heard)
        if m + P > cap:
            cap = 2 * (m + P)
            tp, txy = _grown(tp[:m], cap), _grown2(txy[:m], cap)
        # merge k's old entries (ascending predator) with what k hears now
        i, qo = 0, kptr[k]
        while i < nh or qo < kptr[k + 1]:
            p_new = heard[i] if i < nh else P
            p_old = al_key[b, qo] - k * P if qo < kptr[k + 1] else P
            if p_new <= p_old:
                q = p_new
                l = src[q]
                jdet = dptr[l]  # rank of the detection (l, q): its noise
                while dp[jdet] != q:
                    jdet += 1
                px, py = xp[q, 0] + sig_p * thr[jdet, 0], xp[q, 1] + sig_p * thr[jdet, 1]
                ttl_old = 0.0
                i += 1
                if p_old == p_new:
                    qo += 1
            else:
                q = p_old
                px, py = al_pos[b, qo, 0], al_pos[b, qo, 1]
                ttl_old = al_ttl[b, qo]
                qo += 1
            heard_now = q == p_new
            ttl = pr.alarm_memory(ttl_old, heard_now, t_alarm, dt)
            if pr.alarm_live(ttl, heard_now):
                o_al_key[b, n_new] = k * P + q
                o_al_pos[b, n_new, 0] = px
                o_al_pos[b, n_new, 1] = py
                o_al_ttl[b, n_new] = ttl
                n_new += 1
                if act[k]:
                    tp[m] = q
                    txy[m, 0] = px
                    txy[m, 1] = py
                    m += 1
        for i in range(nh):
            src[heard[i]] = -1
            best[heard[i]] = np.inf
        tptr[k + 1] = m
    o_count[b] = n_new
    for i in range(n_new, o_al_key.shape[1]):  # the free entries, cleared
        o_al_key[b, i] = -1
        o_al_pos[b, i, 0], o_al_pos[b, i, 1], o_al_ttl[b, i] = 0.0, 0.0, 0.0

    # --- prey: behave (§4.4-4.7; a plug-in strategy, docs/model.md §10) ----------------
    edge = p.sim_arena + p.sim_escape_band
    lam, gam, gam_sep, vmax = p.prey_lambda_, p.prey_gamma, p.prey_gamma_sep, p.prey_v_max
    strategy = p.prey_strategy
    # a strategy's normals follow the paper's (strategy_noise)
    o_sn = noise_size(p, N, P, sflag, n_links) if sc.draws(strategy) else 0
    for k in range(N):
        if not alive[b, k]:
            o_v[b, k, 0], o_v[b, k, 1], o_detour[b, k] = 0.0, 0.0, 0.0
            continue
        tx, ty, sx, sy = spacing_separation(k, x, ptr, idx, pd_, member, p.prey_r, r_c,
                                            p.prey_r)
        push_x, push_y = pr.push(tx, ty, sx, sy, gam, gam_sep)
        if escaped[b, k] and hunting:
            vx, vy = pr.hover(x[k, 0], x[k, 1], edge, gam_sep * sx, gam_sep * sy, lam, vmax)
        elif strategy != sc.PAPER and hunting:
            vx, vy = sc.velocity(p, k, x, vel[b, :N], ptr, idx, pd_, member, txy, tp,
                                 tptr[k], tptr[k + 1], vel[b, N:], o_w[b, k, 0],
                                 o_w[b, k, 1], o_vg[b, k, 0], o_vg[b, k, 1], push_x, push_y,
                                 noise[o_sn + k] if sc.draws(strategy) else 0.0)
        elif tptr[k + 1] > tptr[k]:
            vx, vy = pr.evade(x[k, 0], x[k, 1], txy, tp, tptr[k], tptr[k + 1], vel[b, N:],
                              push_x, push_y, p.prey_lambda_e, p.prey_eta, vmax)
        else:
            vx, vy = pr.forage(x[k, 0], x[k, 1], o_w[b, k, 0], o_w[b, k, 1], o_vg[b, k, 0],
                               o_vg[b, k, 1], push_x, push_y, lam, p.prey_beta, vmax)
        o_v[b, k, 0], o_v[b, k, 1], o_detour[b, k] = ob.avoid(
            world, x[k, 0], x[k, 1], vx, vy, detour[b, k], r_av, k_av, vmax)

    # --- predators: centre of gravity x^g by ATC (§5.2) --------------------------------
    sig_g = p.predators_sigma_g
    vptr = np.zeros(P + 1, dtype=np.int64)
    vn = np.empty(max(nvis, 1), dtype=np.int64)
    vmx = np.empty(max(nvis, 1))
    vmy = np.empty(max(nvis, 1))
    m = 0
    for q in range(P):
        for j in range(sptr[q], sptr[q + 1]):
            if sflag[j] & 1:
                n = sidx[j]
                off = o_meas + 2 * m
                vn[m] = n
                e0, e1, _ = estimation.held_noise(
                    hk, hz, nk, nz, m_h, estimation.held_key(estimation.SIGHT, N, P, q, n),
                    win, noise[off], noise[off + 1], 0.0)
                m_h += 1
                vmx[m], vmy[m] = x[n, 0] + sig_g * e0, x[n, 1] + sig_g * e1
                m += 1
        vptr[q + 1] = m
    seen = np.empty(P, dtype=np.bool_)
    psi = np.empty((P, 2))
    mu_g = estimation.gain(p.predators_mu_g, dt)
    for q in range(P):
        seen[q] = vptr[q + 1] > vptr[q]
        gx, gy = xg[b, q, 0], xg[b, q, 1]
        if seen[q]:
            s0, s1 = 0.0, 0.0
            for j in range(vptr[q], vptr[q + 1]):
                s0 += vmx[j]
                s1 += vmy[j]
            cnt = vptr[q + 1] - vptr[q]
            psi[q, 0], psi[q, 1] = estimation.adapt(gx, gy, s0 / cnt, s1 / cnt, mu_g)
        else:
            psi[q, 0], psi[q, 1] = gx, gy
    # the pod's graph: all pairs (P is small), as neighbour lists
    pptr = np.arange(0, P * P + 1, P)
    pidx = np.empty(P * P, dtype=np.int64)
    pdist = np.empty(P * P)
    for k in range(P):
        for l in range(P):
            dx, dy = xp[l, 0] - xp[k, 0], xp[l, 1] - xp[k, 1]
            pidx[k * P + l] = l
            pdist[k * P + l] = math.sqrt(dx * dx + dy * dy)
    if occludes(p, world):  # a link an obstacle cuts is no link (and no spacing)
        for k in range(P):
            for l in range(k + 1, P):
                if ob.blocked(world, xp[k, 0], xp[k, 1], xp[l, 0], xp[l, 1]):
                    pdist[k * P + l] = np.inf
                    pdist[l * P + k] = np.inf
    everyone = np.ones(P, dtype=np.bool_)
    ap = np.empty(P * P)
    estimation.network_weights(p.predators_weights, everyone, pptr, pidx, pdist,
                               p.predators_r_comm, ap)
    lossy_q = lk.imperfect(p.predators_links_loss, p.predators_links_burst,
                           p.predators_links_delay)
    if lossy_q:  # the pod's messages: x^g's psi and the sender's position
        arr_q = np.ones(P * P, dtype=np.bool_)
        age_q = np.zeros(P * P, dtype=np.int64)
        _messages(p, b, noise, o_lk, pptr, pidx, P, N, psi, xp, bad, o_bad, o_msg, slot,
                  age_max, arr_q, age_q, p.predators_links_loss, p.predators_links_burst,
                  p.predators_links_burst_s, p.predators_links_bad_share,
                  p.predators_links_delay, p.predators_links_delay_random)
        hist = o_msg[b, :, N:]
        for k in range(P):
            o_xg[b, k, 0], o_xg[b, k, 1] = lk.combine_heard(pptr, pidx, ap, arr_q, age_q, hist,
                                                            slot, H, k, 0)
            for l in range(P):  # where each predator heard the others were
                q = k * P + l
                if l == k:
                    o_heard[b, k, l, 0], o_heard[b, k, l, 1] = xp[k, 0], xp[k, 1]
                elif arr_q[q] and ap[q] != 0.0:
                    j = (slot - age_q[q]) % H
                    o_heard[b, k, l, 0], o_heard[b, k, l, 1] = hist[j, l, 2], hist[j, l, 3]
                else:
                    o_heard[b, k, l, 0], o_heard[b, k, l, 1] = pod_heard[b, k, l, 0], \
                        pod_heard[b, k, l, 1]
    else:
        for k in range(P):
            o_xg[b, k, 0], o_xg[b, k, 1] = estimation.combine(pptr, pidx, ap, psi, k)
            for l in range(P):
                o_heard[b, k, l, 0], o_heard[b, k, l, 1] = xp[l, 0], xp[l, 1]
    xgn = o_xg[b]
    # the school's velocity as each predator sees it: the change of its x^g, smoothed
    for k in range(P):
        o_vs[b, k, 0], o_vs[b, k, 1] = estimation.smooth_rate(
            vs[b, k, 0], vs[b, k, 1], xgn[k, 0] - xg[b, k, 0], xgn[k, 1] - xg[b, k, 1], dt,
            p.predators_tau_vs)

    # the pod's track of each prey it sees: the step's measurements of it averaged, then
    # adapted like x^g, so that no decision rests on one noisy sample (MODEL.md §5.2)
    sx_, sy_, cnt_ = np.zeros(N), np.zeros(N), np.zeros(N)
    for j in range(nvis):
        n = vn[j]
        sx_[n] += vmx[j]
        sy_[n] += vmy[j]
        cnt_[n] += 1.0
    for n in range(N):
        if cnt_[n] > 0:
            o_xm[b, n, 0], o_xm[b, n, 1] = estimation.adapt(
                xm[b, n, 0], xm[b, n, 1], sx_[n] / cnt_[n], sy_[n] / cnt_[n], mu_g)
        else:
            o_xm[b, n, 0], o_xm[b, n, 1] = xm[b, n, 0], xm[b, n, 1]

    # --- predators: the state machine (§5.5) -------------------------------------------
    vg_ = np.empty(max(nvis, 1))   # tracked distance of each seen prey from x^g_l
    vd_ = np.empty(max(nvis, 1))   # ... and from x^p_l
    for q in range(P):
        for j in range(vptr[q], vptr[q + 1]):
            n = vn[j]
            vg_[j] = norm(o_xm[b, n, 0] - xgn[q, 0], o_xm[b, n, 1] - xgn[q, 1])
            vd_[j] = norm(o_xm[b, n, 0] - xp[q, 0], o_xm[b, n, 1] - xp[q, 1])
    visible_any = nvis > 0
    tb = t[b]
    dist_g = np.empty(P)
    for q in range(P):
        dist_g[q] = norm(xgn[q, 0] - xp[q, 0], xgn[q, 1] - xp[q, 1])
    attack_done = False
    for q in range(P):
        tg = target[b, q] >= 0 and not act[max(target[b, q], 0)]
        attack_done = attack_done or pm.attack_over(mode[b, q], kills[b, q], tg, tb,
                                                    t_entered[b, q], p.predators_t_attack)
    new = np.empty(P, dtype=np.int8)
    dwell = np.empty(P, dtype=np.bool_)
    trp = np.empty(P, dtype=np.int64)
    for q in range(P):
        dwelt = (tb - t_entered[b, q]) >= p.predators_t_dwell - TINY
        tr = trap[b, q]
        trp[q] = tr
        trap_gone = tr >= 0 and not act[max(tr, 0)]
        new[q], dwell[q] = pm.transition(
            mode[b, q], dwelt, trap_gone, pm.trapped_distance(q, tr, vptr, vn, vg_),
            attack_done, dist_g[q], p.predators_r_g, p.predators_r1, p.predators_r_lost)
    pm.select_trap(new, dwell, trp, vptr, vn, vg_, vd_, N, p.predators_r_g, p.predators_r2)
    turn = rr[b] % P
    gap = pm.ring_gap(new == pm.S1, o_heard[b, turn], xgn[turn, 0], xgn[turn, 1])
    go = pm.attack_turn(new, dwell, dist_g, gap, rr[b], p.predators_r2, p.predators_ring_tol,
                        p.predators_gap_tol, visible_any)
    if go:
        new[turn] = pm.S3
    o_rr[b] = rr[b] + (1 if go else 0)
    o_attacks[b] = attacks[b] + (1 if go else 0)
    for q in range(P):
        nw = new[q] if visible_any else pm.RETURN
        entered = nw != mode[b, q]
        o_mode[b, q] = nw
        o_t_entered[b, q] = tb if entered else t_entered[b, q]
        if entered and nw == pm.S1:
            tie = 1.0 if noise[o_tie + q] >= 0 else -1.0
            o_c2[b, q] = pm.encircle_direction(q, xp, xgn[q, 0], xgn[q, 1], tie)
        else:
            o_c2[b, q] = c2[b, q]
        o_trap[b, q] = trp[q] if nw == pm.S2 else -1

    # --- predators: node of interest by LMS (§5.3, paper eq. 3) -------------------------
    nu_p = estimation.gain(p.predators_nu, dt)
    for q in range(P):
        nw = o_mode[b, q]
        tgt = pm.select_target(nw, o_trap[b, q], vptr[q], vptr[q + 1], vn, vg_, vd_)
        o_target[b, q] = tgt
        ox, oy = wp[b, q, 0], wp[b, q, 1]
        if tgt < 0:
            o_wp[b, q, 0], o_wp[b, q, 1] = ox, oy
            o_vw[b, q, 0], o_vw[b, q, 1] = 0.0, 0.0
            continue
        e_d, e_ux, e_uy = estimation.held_noise(
            hk, hz, nk, nz, m_h, estimation.held_key(estimation.TARGET, N, P, q, tgt), win,
            noise[o_d + q], noise[o_u + 2 * q], noise[o_u + 2 * q + 1])
        m_h += 1
        d, ux, uy = estimation.measure_target(xp[q, 0], xp[q, 1], x[tgt, 0], x[tgt, 1],
                                              p.predators_sigma_d, p.predators_sigma_u,
                                              e_d, e_ux, e_uy)
        if tgt != target[b, q]:  # a new node of interest: start at its measurement
            nx_, ny_ = xp[q, 0] + d * ux, xp[q, 1] + d * uy
            o_vw[b, q, 0], o_vw[b, q, 1] = 0.0, 0.0
        else:
            nx_, ny_ = estimation.node_of_interest(p.predators_estimator, ox, oy, xp[q, 0],
                                                   xp[q, 1], d, ux, uy, nu_p)
            o_vw[b, q, 0], o_vw[b, q, 1] = estimation.smooth_rate(
                vw[b, q, 0], vw[b, q, 1], nx_ - ox, ny_ - oy, dt, p.predators_tau_vw)
        o_wp[b, q, 0], o_wp[b, q, 1] = nx_, ny_
    _clear_after(o_held_key[b], nz, m_h if keep else 0)

    # --- predators: behave (§5.1, §5.4; a plug-in strategy, docs/model.md §10) ----------
    strategy = p.predators_strategy
    if strategy != hu.PAPER:  # S0 while any prey is in sight, else RETURN; no attack
        o_rr[b], o_attacks[b] = rr[b], attacks[b]
        for q in range(P):
            nw = pm.S0 if visible_any else pm.RETURN
            o_t_entered[b, q] = tb if nw != mode[b, q] else t_entered[b, q]
            o_mode[b, q], o_c2[b, q], o_trap[b, q] = nw, c2[b, q], -1
    ringed = o_mode[b] == pm.S1
    alone = ringed.sum() < 2
    for q in range(P):
        nw = o_mode[b, q]
        if strategy != hu.PAPER and nw == pm.S0:
            vx, vy = hu.velocity(p, q, xp, pdist[q * P:(q + 1) * P], vn, vptr[q],
                                 vptr[q + 1], o_xm[b], vel[b, :N], xgn[q, 0], xgn[q, 1])
        else:
            arc = pm.slot_arc(q, ringed, o_heard[b, q], xgn[q, 0], xgn[q, 1],
                                  p.predators_r2) \
                if nw == pm.S1 else 0.0
            vdx, vdy = pm.desired_direction(
                nw, xp[q, 0], xp[q, 1], xgn[q, 0], xgn[q, 1], o_vs[b, q, 0], o_vs[b, q, 1],
                o_wp[b, q, 0], o_wp[b, q, 1], o_vw[b, q, 0],
                o_vw[b, q, 1], home[b, q, 0], home[b, q, 1], o_c2[b, q], arc, alone,
                p.predators_r2, p.predators_k_rad, p.predators_k_slot, p.predators_t_lead,
                p.predators_r3, p.predators_c3_rule, p.predators_t_intercept)
            tx, ty, sx, sy = spacing_separation(q, xp, pptr, pidx, pdist, everyone,
                                                p.predators_r_p, p.predators_r_p,
                                                p.predators_r_sep)
            vx, vy = pm.velocity(vdx, vdy, tx, ty, sx, sy, nw == pm.RETURN,
                                 p.predators_lambda_, p.predators_gamma,
                                 p.predators_gamma_sep, p.predators_v_max)
        o_v[b, N + q, 0], o_v[b, N + q, 1], o_detour[b, N + q] = ob.avoid(
            world, xp[q, 0], xp[q, 1], vx, vy, detour[b, N + q], r_av, k_av, p.predators_v_max)

    # --- the food moves (docs/model.md §7) ---------------------------------------------
    rw0, rw1 = (noise[o_rw], noise[o_rw + 1]) if p.food_motion_kind == fd.RANDOM_WALK \
        else (0.0, 0.0)
    o_food[b, 0], o_food[b, 1] = fd.moved(p, world, food_x, food_y, t[b] + dt, rw0, rw1)


@njit(cache=True)
def advance_episode(b, unicycle, use_cells, p, world, N, P, arrays):
    """Move every vehicle of episode ``b`` by its command and apply the events.

    ``arrays``: the batch's state, commands and outputs as one tuple (``batch._moved``).

    Point mass: ``x <- x + dt v``, the heading that of ``v`` (held below ``v_eps``); the
    reference is the vehicle. Unicycle (MODEL.md §2 REVISED): over sub-steps of at most
    ``vehicle.h`` seconds each vehicle's reference, a virtual leader, moves with the
    command ``v`` at its heading ``theta_d``, fed forward with the command's smoothed turn
    rate ``omega_d`` (:func:`~baitball.models.control.command_rate`), and is held within
    ``lead_max`` of its vehicle (:func:`~baitball.models.control.leash`); the vehicle
    tracks it by its group's law, the inputs saturated and integrated. Kills are looked
    for along each sub-step's segment, among the prey within reach of each predator.

    ``world``: no move enters an obstacle, every one slides along its surface
    (:func:`~baitball.models.obstacles.slide`), and no predator kills through one.
    ``food``: where the food is at the end of the step (decided).
    """
    (pos, theta, ref, alive, escaped, active, v_cmd, raw_mask, raw_u, has_raw, home, food,
     track_sq, track_n, kill_time, killer, escape_time, steps, o_pos, o_theta, o_ref,
     o_err_pos, o_err_head, o_track_sq, o_track_n, o_alive, o_escaped, o_kill_time, o_killer,
     o_escape_time, o_kills, o_end, o_done, o_t, o_steps, o_vel, o_vel_cmd) = arrays
    M = N + P
    dt = p.sim_dt
    skin = p.world_skin
    movable = np.empty(M, dtype=np.bool_)  # dead prey stay put
    for i in range(M):
        movable[i] = i >= N or alive[b, i]
    x0 = pos[b, :N]
    # kill candidates: active prey within reach of each predator over the step
    reach = dt * p.vehicle_u1_margin * (p.prey_v_max + p.predators_v_max)
    g = make_grid(use_cells, x0, active[b], neighbour_radius(p))
    buf = np.empty(N, dtype=np.int64)
    cptr = np.zeros(P + 1, dtype=np.int64)
    cap = 16
    cn = np.empty(cap, dtype=np.int64)
    rad = p.prey_r_kill + reach * 1.000001 + 1e-9
    m = 0
    # without cells every predator's candidates are all the active prey: listed once
    n_all = 0 if use_cells else candidates(use_cells, active[b], g, x0, 0.0, 0.0, rad, buf)
    for q in range(P):
        cnt = n_all
        if use_cells:
            cnt = candidates(use_cells, active[b], g, x0, pos[b, N + q, 0], pos[b, N + q, 1],
                             rad, buf)
            sort_small(buf[:cnt])
        if m + cnt > cap:
            cap = 2 * (m + cnt)
            cn = _grown(cn[:m], cap)
        for j in range(cnt):
            n = buf[j]
            dx = pos[b, N + q, 0] - x0[n, 0]
            dy = pos[b, N + q, 1] - x0[n, 1]
            if not use_cells or math.sqrt(dx * dx + dy * dy) <= rad:
                cn[m] = n
                m += 1
        cptr[q + 1] = m
    kd = np.full(max(m, 1), np.inf)
    if not unicycle:
        for i in range(M):
            vx, vy = v_cmd[b, i, 0], v_cmd[b, i, 1]
            o_pos[b, i, 0], o_pos[b, i, 1] = ob.slide(
                world, pos[b, i, 0], pos[b, i, 1], pos[b, i, 0] + dt * vx,
                pos[b, i, 1] + dt * vy, skin)
            o_err_pos[b, i], o_err_head[b, i] = 0.0, 0.0
            o_track_sq[b, i, 0], o_track_sq[b, i, 1] = track_sq[b, i, 0], track_sq[b, i, 1]
            o_track_n[b, i] = track_n[b, i]
            th = math.atan2(vy, vx) if norm(vx, vy) > p.sim_v_eps else theta[b, i]
            o_theta[b, i] = th
            o_ref[b, i, 0], o_ref[b, i, 1] = o_pos[b, i, 0], o_pos[b, i, 1]
            o_ref[b, i, 2], o_ref[b, i, 3] = th, 0.0
        for q in range(P):
            for j in range(cptr[q], cptr[q + 1]):
                n = cn[j]
                kd[j] = segment_distance(pos[b, n, 0], pos[b, n, 1], o_pos[b, n, 0],
                                         o_pos[b, n, 1], pos[b, N + q, 0], pos[b, N + q, 1],
                                         o_pos[b, N + q, 0], o_pos[b, N + q, 1])
    else:
        nsub = dynamics.substeps(dt, p.vehicle_h)
        h = dt / nsub
        om = p.vehicle_omega_max
        kind_q = p.controller_kind_predators if p.controller_kind_predators >= 0 \
            else p.controller_kind
        gp = _gains(p, p.controller_kind)
        gq = _gains(p, kind_q)
        u1_prey = p.vehicle_u1_margin * p.prey_v_max
        u1_pred = p.vehicle_u1_margin * p.predators_v_max
        cur = np.empty((M, 3))
        nxt = np.empty((M, 3))
        rf = np.empty((M, 4))  # the references (virtual leaders), MODEL.md §2 REVISED
        sq = np.zeros((M, 2))
        vd = np.empty(M)
        vx = np.empty(M)
        vy = np.empty(M)
        for i in range(M):
            cur[i, 0], cur[i, 1], cur[i, 2] = pos[b, i, 0], pos[b, i, 1], theta[b, i]
            vx[i], vy[i] = (v_cmd[b, i, 0], v_cmd[b, i, 1]) if movable[i] else (0.0, 0.0)
            vd[i] = norm(vx[i], vy[i])
            # the command's heading and its rate, for the whole step
            th_prev = ref[b, i, 2]
            th_d = control.command_heading(vd[i], math.atan2(vy[i], vx[i]), th_prev,
                                           p.sim_v_eps)
            rf[i, 0], rf[i, 1], rf[i, 2] = ref[b, i, 0], ref[b, i, 1], th_d
            rf[i, 3] = control.command_rate(ref[b, i, 3], th_d, th_prev, dt,
                                            p.vehicle_tau_omega)
        for jsub in range(nsub):
            for i in range(M):
                prey = i < N
                th = cur[i, 2]
                omd = rf[i, 3]
                x_e, y_e, th_e = control.tracking_error(cur[i, 0], cur[i, 1], th, rf[i, 0],
                                                        rf[i, 1], rf[i, 2])
                if prey:
                    u1, u2 = control.law(p.controller_kind, gp[0], gp[1], gp[2], x_e, y_e,
                                         th_e, vd[i], omd)
                else:
                    u1, u2 = control.law(kind_q, gq[0], gq[1], gq[2], x_e, y_e, th_e,
                                         vd[i], omd)
                raw = has_raw and raw_mask[b, i]
                if raw:
                    u1, u2 = raw_u[b, i, 0], raw_u[b, i, 1]
                u1, u2 = dynamics.saturate(u1, u2, u1_prey if prey else u1_pred, om)
                if not movable[i]:
                    u1, u2 = 0.0, 0.0
                nxt[i, 0], nxt[i, 1], nxt[i, 2] = dynamics.integrate(
                    p.vehicle_integrator, cur[i, 0], cur[i, 1], th, u1, u2, h)
                if movable[i]:
                    nxt[i, 0], nxt[i, 1] = ob.slide(world, cur[i, 0], cur[i, 1], nxt[i, 0],
                                                    nxt[i, 1], skin)
                if raw:  # under raw inputs the reference rides on the vehicle
                    rf[i, 0], rf[i, 1], rf[i, 2] = nxt[i, 0], nxt[i, 1], nxt[i, 2]
                    rf[i, 3] = u2
                else:
                    # the leader moves with the command (x_r' = v), on a leash
                    rf[i, 0], rf[i, 1] = control.leash(
                        rf[i, 0] + h * vx[i], rf[i, 1] + h * vy[i], nxt[i, 0], nxt[i, 1],
                        p.vehicle_lead_max)
                if movable[i]:
                    sq[i, 0] += x_e * x_e + y_e * y_e
                    sq[i, 1] += th_e * th_e
            for q in range(P):
                for j in range(cptr[q], cptr[q + 1]):
                    n = cn[j]
                    d = segment_distance(cur[n, 0], cur[n, 1], nxt[n, 0], nxt[n, 1],
                                         cur[N + q, 0], cur[N + q, 1], nxt[N + q, 0],
                                         nxt[N + q, 1])
                    kd[j] = min(kd[j], d)
            cur, nxt = nxt, cur
        for i in range(M):
            o_pos[b, i, 0], o_pos[b, i, 1], o_theta[b, i] = cur[i, 0], cur[i, 1], cur[i, 2]
            for c in range(4):
                o_ref[b, i, c] = rf[i, c]
            o_err_pos[b, i] = math.sqrt(sq[i, 0] / nsub)
            o_err_head[b, i] = math.sqrt(sq[i, 1] / nsub)
            o_track_sq[b, i, 0] = track_sq[b, i, 0] + sq[i, 0]
            o_track_sq[b, i, 1] = track_sq[b, i, 1] + sq[i, 1]
            o_track_n[b, i] = track_n[b, i] + (float(nsub) if movable[i] else 0.0)
    # --- kills, escapes and the end (§4.7) ---------------------------------------------
    if ob.count(world) > 0:  # no kill through an obstacle
        for q in range(P):
            for j in range(cptr[q], cptr[q + 1]):
                n = cn[j]
                if kd[j] <= p.prey_r_kill and ob.blocked(
                        world, o_pos[b, n, 0], o_pos[b, n, 1], o_pos[b, N + q, 0],
                        o_pos[b, N + q, 1]):
                    kd[j] = np.inf
    best = np.full(N, np.inf)
    who = np.zeros(N, dtype=np.int64)
    events.first_kills(cptr, cn, kd, best, who)
    for q in range(P):
        o_kills[b, q] = 0
    tn = events.clock(steps[b] + 1, dt)
    any_active = False
    food_ok = True
    for k in range(N):
        dead = events.killed(active[b, k], best[k], p.prey_r_kill)
        al = alive[b, k] and not dead
        o_alive[b, k] = al
        if dead:
            o_kill_time[b, k] = tn
            o_killer[b, k] = who[k]
            o_kills[b, who[k]] += 1
        else:
            o_kill_time[b, k] = kill_time[b, k]
            o_killer[b, k] = killer[b, k]
        now = al and not escaped[b, k] and events.outside(o_pos[b, k, 0], o_pos[b, k, 1],
                                                          p.sim_arena)
        o_escaped[b, k] = escaped[b, k] or now
        o_escape_time[b, k] = tn if now else escape_time[b, k]
        any_active = any_active or (al and not o_escaped[b, k])
        if al and not events.at(o_pos[b, k, 0], o_pos[b, k, 1], food[b, 0], food[b, 1],
                                p.sim_food_tol):
            food_ok = False
    home_ok = True
    for q in range(P):
        if not events.at(o_pos[b, N + q, 0], o_pos[b, N + q, 1], home[b, q, 0], home[b, q, 1],
                         p.sim_home_tol):
            home_ok = False
    o_end[b] = events.end_reason(any_active, home_ok, food_ok, tn, p.sim_t_max)
    o_done[b] = o_end[b] != events.RUNNING
    o_t[b] = tn
    o_steps[b] = steps[b] + 1
    for i in range(M):
        for c in range(2):
            o_vel[b, i, c] = (o_pos[b, i, c] - pos[b, i, c]) / dt
            o_vel_cmd[b, i, c] = v_cmd[b, i, c]


@njit(cache=True)
def strategy_noise(p, N):
    """Normals a prey strategy draws in a step after :func:`noise_size`'s: one per prey
    for Couzin's and Vicsek's angular noise (:func:`~baitball.models.schooling.draws`),
    none for the others, so that the paper's runs keep their draws."""
    return N if sc.draws(p.prey_strategy) else 0
