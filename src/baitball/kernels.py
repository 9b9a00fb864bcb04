"""Compiled kernels of the ``fast`` and ``sparse`` backends (numba).

The reference engine (:mod:`baitball.engine`) is dense numpy: ``(B, N, N)`` neighbour
arrays, ``(B, N, P, 2)`` threat measurements. These kernels compute the same step as
loops over episodes, agents and the pairs in range, with the reference's arithmetic in the
reference's order (MODEL.md symbols in the comments), so that

* ``backend="fast"`` keeps the reference State and noise layout and gives the reference
  results bit for bit (tests/test_bench.py checks it on the paper scenario, both modes);
* ``backend="sparse"`` finds neighbours with cell lists (O(N) per step at a fixed
  density), draws noise only for the pairs in range (a measured predator for each
  detection, a measured prey for each visible prey) and keeps the alarm memory as a list
  (``State.alarm_key``), so nothing of size ``N x N`` or ``N x P`` is ever allocated. Its
  noise stream differs from the reference's (same distributions, other draws); with every
  noise scale at zero it gives the reference results bit for bit too, unless a predator
  settles its encircling direction by the coin (an even split of the other predators about
  its line to x^g), which is drawn from the stream.

Sums over neighbours run in ascending neighbour index, as numpy reduces a non-last axis,
so a sparse sum equals the dense one. ``atan2`` and ``hypot`` are left to numpy between the
kernels: numpy's SIMD versions differ from libm's in the last bit; ``sin``, ``cos``,
``sqrt`` and ``fmod`` agree.

Only :mod:`baitball.engine` imports this module, and only for a fast backend.
"""

from __future__ import annotations

import math
import os

import numpy as np

try:
    import numba
    from numba import njit

    from . import streams
except ImportError:  # pragma: no cover - reported by engine.init
    numba = None

from .engine import Decision, external_commands
from .state import RESOLVED, RUNNING, T_MAX, State

_TINY = 1e-9
_PI = math.pi
_TWO_PI = 2.0 * math.pi
#: Prey counts from which neighbours are found with cell lists rather than all pairs.
#: Either way the neighbour lists are the same, sorted by index: only the cost differs.
CELL_THRESHOLD = 64
#: Episodes per thread below which a batch runs on one thread.
PARALLEL_THRESHOLD = 8

# indices of the float parameters in ``prm``
(F_DT, F_RC, F_RNB, F_SQK, F_MU, F_NU, F_R, F_LAM, F_BETA, F_GAM, F_VMAX, F_RD, F_SIGP,
 F_LAME, F_ETA, F_TALARM, F_ARENA, F_BAND, F_LAMP, F_GAMP, F_GSEP, F_RP, F_RSEP, F_VMAXP,
 F_RSENSE, F_RCOMM, F_SIGG, F_MUG, F_NUP, F_SIGD, F_SIGU, F_VWS, F_R1, F_R2, F_KRAD, F_R3,
 F_RG, F_RING, F_TATT, F_TDWELL, F_RLOST, F_FOODX, F_FOODY, F_RKILL, F_REACH, F_VEPS,
 F_HOMETOL, F_FOODTOL, F_TMAX, F_OMAX, F_U1P, F_U1Q, F_G1P, F_G2P, F_G3P, F_G1Q, F_G2Q,
 F_G3Q) = range(58)
# indices of the integer parameters in ``iprm``
I_WPREY, I_WPRED, I_EST, I_KPREY, I_KPRED, I_NSUB, I_INTEG = range(7)
_RULES = {"uniform": 0, "metropolis": 1, "relative-degree": 2}
_KINDS = {"paper": 0, "kanayama": 1, "jiang-nijmeijer": 2}


def params(cfg):
    """The configuration as the kernels' flat parameter arrays ``(prm, iprm)``."""
    pr, pd, sim, veh, ctl = cfg.prey, cfg.predators, cfg.sim, cfg.vehicle, cfg.controller
    kp, kq = ctl.kind, ctl.kind_predators or ctl.kind
    gp, gq = list(ctl.gains(kp).values()), list(ctl.gains(kq).values())
    reach = sim.dt * veh.u1_margin * (pr.v_max + pd.v_max)  # most a pair can close in dt
    prm = np.array([
        sim.dt, pr.r_c, max(pr.r_c, pr.r), math.sqrt(pr.kappa), pr.mu, pr.nu, pr.r,
        pr.lambda_, pr.beta, pr.gamma, pr.v_max, pr.r_d, pr.sigma_p, pr.lambda_e, pr.eta,
        pr.t_alarm, sim.arena, sim.escape_band, pd.lambda_, pd.gamma, pd.gamma_sep, pd.r_p,
        pd.r_sep, pd.v_max, pd.r_sense, pd.r_comm, pd.sigma_g, pd.mu_g, pd.nu, pd.sigma_d,
        pd.sigma_u, pd.v_w_smoothing, pd.r1, pd.r2, pd.k_rad, pd.r3, pd.r_g, pd.ring_tol,
        pd.t_attack, pd.t_dwell, pd.r_lost, cfg.food.position[0], cfg.food.position[1],
        pr.r_kill, reach, sim.v_eps, sim.home_tol, sim.food_tol, sim.t_max, veh.omega_max,
        veh.u1_margin * pr.v_max, veh.u1_margin * pd.v_max, *gp, *gq], dtype=np.float64)
    iprm = np.array([_RULES[pr.weights], _RULES[pd.weights],
                     0 if pd.estimator == "q-lms" else 1, _KINDS[kp], _KINDS[kq], sim.n_sub,
                     0 if veh.integrator == "arc" else 1], dtype=np.int64)
    return prm, iprm


if numba is not None:

    # --- scalar helpers, each the exact arithmetic of its numpy counterpart ------------

    @njit(cache=True)
    def _remainder(a, b):
        # numpy's npy_divmod (np.remainder)
        mod = np.fmod(a, b)
        if mod != 0.0:
            if (b < 0) != (mod < 0):
                mod += b
        else:
            mod = math.copysign(0.0, b)
        return mod

    @njit(cache=True)
    def _wrap(a):
        # dynamics.wrap: angles in range unchanged
        if a >= -_PI and a < _PI:
            return a
        w = _remainder(a + _PI, _TWO_PI) - _PI
        if w >= _PI:
            w = w - _TWO_PI
        return w

    @njit(cache=True)
    def _sinc(x):
        # np.sinc(x / pi) = sin(x)/x, as numpy computes it
        t = x / _PI
        if t == 0.0:
            t = 1.0e-20
        y = _PI * t
        return math.sin(y) / y

    @njit(cache=True)
    def _norm(x, y):
        return math.sqrt(x * x + y * y)

    @njit(cache=True)
    def _unit(x, y):
        n = math.sqrt(x * x + y * y)
        if n > 0:
            return x / n, y / n
        return 0.0, 0.0

    @njit(cache=True)
    def _clip(x, y, vm):
        # geometry.clip_norm
        n = math.sqrt(x * x + y * y)
        s = vm / n if n > vm else 1.0
        return x * s, y * s

    @njit(cache=True)
    def _sat(x, y):
        # geometry.saturate_unit with s = 1
        n = math.sqrt(x * x + y * y)
        s = 1.0 / n if n > 1.0 else 1.0
        return x * s, y * s

    @njit(cache=True)
    def _sign(v):
        # np.sign: +-1, 0.0 for either zero, NaN for NaN
        if v > 0:
            return 1.0
        if v < 0:
            return -1.0
        if v == 0:
            return 0.0
        return v

    @njit(cache=True)
    def _tie(k, l):
        # prey._tie_directions: the push direction of coincident agents k, l
        ang = 2.399963229728653 * (k + l)
        side = 1.0 if l > k else -1.0
        return side * math.cos(ang), side * math.sin(ang)

    # --- neighbour search ---------------------------------------------------------------

    @njit(cache=True)
    def _cells(x, include, cs):
        """Cell list of the included points: (x0, y0, cs, nx, ny, start, items)."""
        N = x.shape[0]
        x0, y0, x1, y1 = np.inf, np.inf, -np.inf, -np.inf
        n_in = 0
        for i in range(N):
            if include[i]:
                n_in += 1
                x0 = min(x0, x[i, 0])
                x1 = max(x1, x[i, 0])
                y0 = min(y0, x[i, 1])
                y1 = max(y1, x[i, 1])
        if n_in == 0:
            x0, y0, x1, y1 = 0.0, 0.0, 0.0, 0.0
        # a spread-out swarm gets coarser cells: the cost, never the result, changes
        while ((x1 - x0) / cs + 1) * ((y1 - y0) / cs + 1) > 4 * N + 16:
            cs *= 2.0
        nx = int((x1 - x0) / cs) + 1
        ny = int((y1 - y0) / cs) + 1
        start = np.zeros(nx * ny + 1, dtype=np.int64)
        cell = np.full(N, -1, dtype=np.int64)
        for i in range(N):
            if include[i]:
                c = int((x[i, 0] - x0) / cs) + nx * int((x[i, 1] - y0) / cs)
                cell[i] = c
                start[c + 1] += 1
        for c in range(nx * ny):
            start[c + 1] += start[c]
        fill = start[:-1].copy()
        items = np.empty(max(n_in, 1), dtype=np.int64)
        for i in range(N):
            c = cell[i]
            if c >= 0:
                items[fill[c]] = i
                fill[c] += 1
        return x0, y0, cs, nx, ny, start, items

    @njit(cache=True)
    def _sort_small(a, n):
        # insertion sort of a[:n] in place: the cells' runs are already ascending
        if n > 64:
            a[:n] = np.sort(a[:n])
            return
        for i in range(1, n):
            v = a[i]
            j = i - 1
            while j >= 0 and a[j] > v:
                a[j + 1] = a[j]
                j -= 1
            a[j + 1] = v

    @njit(cache=True)
    def _candidates(use_cells, include, grid, x, px, py, rad, buf, ordered=True):
        """Included points possibly within ``rad`` of (px, py), ascending; their count.

        A superset (the radius is padded): callers test the exact distance.
        """
        if not use_cells:
            cnt = 0
            for i in range(include.shape[0]):
                if include[i]:
                    buf[cnt] = i
                    cnt += 1
            return cnt
        x0, y0, cs, nx, ny, start, items = grid
        pad = rad * (1.0 + 1e-9) + 1e-12
        pad2 = pad * pad
        ia = max(int(math.floor((px - pad - x0) / cs)), 0)
        ib = min(int(math.floor((px + pad - x0) / cs)), nx - 1)
        ja = max(int(math.floor((py - pad - y0) / cs)), 0)
        jb = min(int(math.floor((py + pad - y0) / cs)), ny - 1)
        cnt = 0
        for j in range(ja, jb + 1):
            for i in range(ia, ib + 1):
                c = i + nx * j
                for q in range(start[c], start[c + 1]):
                    i_ = items[q]
                    if include[i_]:
                        dx, dy = x[i_, 0] - px, x[i_, 1] - py
                        if dx * dx + dy * dy <= pad2:
                            buf[cnt] = i_
                            cnt += 1
        if ordered:
            _sort_small(buf, cnt)
        return cnt

    @njit(cache=True)
    def _grid(use_cells, x, include, cs):
        if use_cells:
            return _cells(x, include, cs)
        return 0.0, 0.0, 1.0, 1, 1, np.zeros(2, dtype=np.int64), np.zeros(1, dtype=np.int64)

    @njit(cache=True)
    def _prey_pairs(use_cells, grid, x, alive, R):
        """CSR of the pairs (k, l) of living prey with ||x_l - x_k|| <= R, k included,
        sorted by k then l: ptr, idx, dist.

        The relation is symmetric: each l, ascending, appends itself to the rows of its
        neighbours k, so every row comes out sorted with no sort (two sweeps: count,
        fill).
        """
        N = x.shape[0]
        R2 = R * R * (1.0 + 1e-9)
        ptr = np.zeros(N + 1, dtype=np.int64)
        buf = np.empty(N, dtype=np.int64)
        idx = np.empty(0, dtype=np.int64)
        dd = np.empty(0)
        fill = ptr[:-1].copy()
        for sweep in range(2):
            if sweep == 1:
                for k in range(N):
                    ptr[k + 1] += ptr[k]
                m = ptr[N]
                idx = np.empty(m, dtype=np.int64)
                dd = np.empty(m)
                fill = ptr[:-1].copy()
            for l in range(N):
                if not alive[l]:
                    continue
                if use_cells:  # the cells around l, read in place
                    x0, y0, cs, nx, ny, start, items = grid
                    pad = R * (1.0 + 1e-9) + 1e-12
                    ia = max(int(math.floor((x[l, 0] - pad - x0) / cs)), 0)
                    ib = min(int(math.floor((x[l, 0] + pad - x0) / cs)), nx - 1)
                    ja = max(int(math.floor((x[l, 1] - pad - y0) / cs)), 0)
                    jb = min(int(math.floor((x[l, 1] + pad - y0) / cs)), ny - 1)
                    cnt = 0
                    for jc in range(ja, jb + 1):
                        for q in range(start[ia + nx * jc], start[ib + nx * jc + 1]):
                            buf[cnt] = items[q]
                            cnt += 1
                else:
                    cnt = _candidates(False, alive, grid, x, 0.0, 0.0, R, buf, False)
                for j in range(cnt):
                    k = buf[j]
                    dx = x[l, 0] - x[k, 0]
                    dy = x[l, 1] - x[k, 1]
                    s2 = dx * dx + dy * dy
                    if s2 > R2:  # surely out: spare the sqrt (the test below is exact)
                        continue
                    d = math.sqrt(s2)
                    if d <= R:
                        if sweep == 0:
                            ptr[k + 1] += 1
                        else:
                            q = fill[k]
                            idx[q], dd[q] = l, d
                            fill[k] = q + 1
        return ptr, idx, dd

    @njit(cache=True)
    def _weights(rule, n_k, n_l, total_k):
        """a_lk for a link l != k (estimation.combination_weights)."""
        if rule == 0:
            return 1.0 / n_k
        if rule == 1:
            return 1.0 / max(n_k, n_l)
        return n_l / total_k

    # --- sensing (shared by both phases of the sparse backend) --------------------------

    @njit(cache=True)
    def _sense(use_cells, x, active, xp, r_d, r_sense):
        """Per predator, the active prey it sees (d <= r_sense) or is detected by
        (d < r_d): CSR by predator, prey ascending, flags 1 seen, 2 detects; and the
        number of detections.

        With cells, the predators go in a grid of their own and each prey, ascending,
        pushes itself onto the lists of the predators near it (two passes).
        """
        N, P = x.shape[0], xp.shape[0]
        rad = max(r_d, r_sense)
        rad2 = rad * rad * (1.0 + 1e-9)
        ptr = np.zeros(P + 1, dtype=np.int64)
        everyone = np.ones(P, dtype=np.bool_)
        pgrid = _grid(use_cells, xp, everyone, rad)
        buf = np.empty(P, dtype=np.int64)
        n_det = 0
        idx = np.empty(0, dtype=np.int64)
        flags = np.empty(0, dtype=np.int8)
        fill = ptr[:-1].copy()
        for sweep in range(2):
            if sweep == 1:
                for p in range(P):
                    ptr[p + 1] += ptr[p]
                idx = np.empty(ptr[P], dtype=np.int64)
                flags = np.empty(ptr[P], dtype=np.int8)
                fill = ptr[:-1].copy()
            for n in range(N):
                if not active[n]:
                    continue
                cnt = _candidates(use_cells, everyone, pgrid, xp, x[n, 0], x[n, 1], rad, buf,
                                  False)
                for j in range(cnt):
                    p = buf[j]
                    dx = xp[p, 0] - x[n, 0]
                    dy = xp[p, 1] - x[n, 1]
                    s2 = dx * dx + dy * dy
                    if s2 > rad2:
                        continue
                    d = math.sqrt(s2)
                    f = 0
                    if d <= r_sense:
                        f += 1
                    if d < r_d:
                        f += 2
                    if f:
                        if sweep == 0:
                            ptr[p + 1] += 1
                            n_det += f >> 1
                        else:
                            q = fill[p]
                            idx[q], flags[q] = n, f
                            fill[p] = q + 1
        return ptr, idx, flags, n_det

    @njit(cache=True)
    def _find(a, lo, hi, v):
        # position of v in the ascending a[lo:hi], -1 if absent
        j = lo + np.searchsorted(a[lo:hi], v)
        return j if j < hi and a[j] == v else -1

    @njit(cache=True)
    def _structures(use_cells, prm, x, alive, escaped, xp):
        """The neighbour lists of one episode: prey pairs within max(r_c, r) and the
        prey each predator sees or is detected by (see _prey_pairs, _sense)."""
        act = alive & ~escaped
        grid = _grid(use_cells, x, alive, prm[F_RNB])
        ptr, idx, pd_ = _prey_pairs(use_cells, grid, x, alive, prm[F_RNB])
        sptr, sidx, sflag, n_det = _sense(use_cells, x, act, xp, prm[F_RD], prm[F_RSENSE])
        return ptr, idx, pd_, sptr, sidx, sflag, n_det

    @njit(cache=True)
    def _structures_listed(use_cells, prm, x, alive, escaped, xp, vptr, vidx):
        """_structures with the prey pairs filtered from a Verlet list (the same CSR)."""
        N, R = x.shape[0], prm[F_RNB]
        R2 = R * R * (1.0 + 1e-9)
        ptr = np.zeros(N + 1, dtype=np.int64)
        idx, dd = np.empty(vidx.shape[0], dtype=np.int64), np.empty(vidx.shape[0])
        m = 0
        for k in range(N):
            if alive[k]:
                for q in range(vptr[k], vptr[k + 1]):  # ascending l, as _prey_pairs
                    l = vidx[q]
                    if not alive[l]:
                        continue
                    dx = x[l, 0] - x[k, 0]
                    dy = x[l, 1] - x[k, 1]
                    s2 = dx * dx + dy * dy
                    if s2 > R2:
                        continue
                    d = math.sqrt(s2)
                    if d <= R:
                        idx[m], dd[m] = l, d
                        m += 1
            ptr[k + 1] = m
        sptr, sidx, sflag, n_det = _sense(use_cells, x, alive & ~escaped, xp, prm[F_RD],
                                          prm[F_RSENSE])
        return ptr, idx[:m].copy(), dd[:m].copy(), sptr, sidx, sflag, n_det

    @njit(cache=True)
    def _moved_far(x, x0, r):
        # has some point moved more than r since x0?
        for i in range(x.shape[0]):
            dx, dy = x[i, 0] - x0[i, 0], x[i, 1] - x0[i, 1]
            if dx * dx + dy * dy > r * r:
                return True
        return False

    # --- decide: sense, estimate, behave (engine.decide) --------------------------------

    @njit(cache=True)
    def _decide_one(b, dense, prm, iprm, noise, base, N, P,
                    ptr, idx, pd_, sptr, sidx, sflag, n_det,
                    pos, vel, alive, escaped, t, st_w, st_vg, al_pos, al_ttl, al_key,
                    mode, t_entered, c2, target, trap, wp, vw, xg, home, kills, rr, attacks,
                    o_w, o_vg, o_al_pos, o_al_ttl, o_al_key, o_mode, o_t_entered, o_c2,
                    o_target, o_trap, o_wp, o_vw, o_xg, o_rr, o_attacks, o_v, o_count):
        dt = prm[F_DT]
        x = pos[b, :N]
        xp = pos[b, N:]
        foodx, foody = prm[F_FOODX], prm[F_FOODY]
        act = np.empty(N, dtype=np.bool_)
        hunting = False
        for k in range(N):
            act[k] = alive[b, k] and not escaped[b, k]
            hunting = hunting or act[k]
        member = np.empty(N, dtype=np.bool_)
        for k in range(N):
            member[k] = act[k] if hunting else alive[b, k]
        if dense:
            o_food, o_thr, o_meas = base, base + 2 * N, base + 2 * N + 2 * N * P
            o_d = base + 2 * N + 4 * N * P
        else:
            o_food, o_d = base, base + 2 * N
            o_thr = base + 2 * N + 4 * P
        o_u, o_tie = o_d + P, o_d + 3 * P

        # --- prey: neighbourhoods N_k and the combination weights A (§4.2) ----------
        r_c = prm[F_RC]
        nk = np.zeros(N)      # n_k = |N_k| (k included) over members
        for k in range(N):
            if member[k]:
                c = 0
                for q in range(ptr[k], ptr[k + 1]):
                    if member[idx[q]] and pd_[q] <= r_c:
                        c += 1
                nk[k] = c
        rule = iprm[I_WPREY]
        tot = np.zeros(N)     # sum_{m in N_k} n_m (relative-degree)
        if rule == 2:
            for k in range(N):
                if member[k]:
                    s = 0.0
                    for q in range(ptr[k], ptr[k + 1]):
                        l = idx[q]
                        if member[l] and pd_[q] <= r_c:
                            s += nk[l]
                    tot[k] = s
        a = np.zeros(idx.shape[0])  # a_lk of pair (k, l), the self pair a_kk
        for k in range(N):
            if not member[k]:
                for q in range(ptr[k], ptr[k + 1]):
                    if idx[q] == k:
                        a[q] = 1.0
                continue
            s = 0.0
            qk = -1
            for q in range(ptr[k], ptr[k + 1]):
                l = idx[q]
                if l == k:
                    qk = q
                elif member[l] and pd_[q] <= r_c:
                    a[q] = _weights(rule, nk[k], nk[l], tot[k])
                    s += a[q]
            if rule == 1:
                a[qk] = 1.0 - s
            else:
                a[qk] = _weights(rule, nk[k], nk[k], tot[k])
        # --- ATC of the food estimate w_k and the school velocity v^g (§4.1-4.3) -----
        sqk = prm[F_SQK]
        mu, nu = prm[F_MU], prm[F_NU]
        psi_w = np.empty((N, 2))
        psi_v = np.empty((N, 2))
        for k in range(N):
            wx, wy = st_w[b, k, 0], st_w[b, k, 1]
            if alive[b, k]:
                fx, fy = foodx - x[k, 0], foody - x[k, 1]
                sc = sqk * math.sqrt(fx * fx + fy * fy)
                qx = foodx + sc * noise[o_food + 2 * k]
                qy = foody + sc * noise[o_food + 2 * k + 1]
                psi_w[k, 0] = wx + mu * (qx - wx)
                psi_w[k, 1] = wy + mu * (qy - wy)
            else:
                psi_w[k, 0], psi_w[k, 1] = wx, wy
            gx, gy = st_vg[b, k, 0], st_vg[b, k, 1]
            if member[k]:
                psi_v[k, 0] = gx + nu * (vel[b, k, 0] - gx)
                psi_v[k, 1] = gy + nu * (vel[b, k, 1] - gy)
            else:
                psi_v[k, 0], psi_v[k, 1] = gx, gy
        for k in range(N):
            s0, s1, s2, s3 = 0.0, 0.0, 0.0, 0.0
            for q in range(ptr[k], ptr[k + 1]):
                aq = a[q]
                if aq != 0.0:
                    l = idx[q]
                    s0 += aq * psi_w[l, 0]
                    s1 += aq * psi_w[l, 1]
                    s2 += aq * psi_v[l, 0]
                    s3 += aq * psi_v[l, 1]
            if not alive[b, k]:  # dead prey are in no list: a_kk = 1
                s0, s1, s2, s3 = psi_w[k, 0], psi_w[k, 1], psi_v[k, 0], psi_v[k, 1]
            o_w[b, k, 0], o_w[b, k, 1] = s0, s1
            o_vg[b, k, 0], o_vg[b, k, 1] = s2, s3

        # --- prey: threats with a one-hop alarm (§4.6) --------------------------------
        # detections by prey: CSR by l of the predators p it detects, ascending p
        dptr = np.zeros(N + 1, dtype=np.int64)
        for j in range(sidx.shape[0]):
            if sflag[j] & 2:
                dptr[sidx[j] + 1] += 1
        for k in range(N):
            dptr[k + 1] += dptr[k]
        dfill = dptr[:-1].copy()
        dp = np.empty(max(n_det, 1), dtype=np.int64)
        for p in range(P):
            for j in range(sptr[p], sptr[p + 1]):
                if sflag[j] & 2:
                    l = sidx[j]
                    dp[dfill[l]] = p
                    dfill[l] += 1
        sig_p = prm[F_SIGP]
        t_alarm = prm[F_TALARM]
        best = np.full(P, np.inf)
        src = np.full(P, -1, dtype=np.int64)
        heard_p = np.empty(P, dtype=np.int64)
        # threat_on entries of each prey: (k, p, position), ascending p
        tptr = np.zeros(N + 1, dtype=np.int64)
        cap = 16
        tp = np.empty(cap, dtype=np.int64)
        txy = np.empty((cap, 2))
        m = 0
        if not dense:
            kptr = np.zeros(N + 1, dtype=np.int64)  # old alarm entries of each prey
            n_old = 0
            while n_old < al_key.shape[1] and al_key[b, n_old] >= 0:
                kptr[al_key[b, n_old] // P + 1] += 1
                n_old += 1
            for k in range(N):
                kptr[k + 1] += kptr[k]
            n_new = 0
        for k in range(N):
            nh = 0
            if member[k]:
                for q in range(ptr[k], ptr[k + 1]):
                    l = idx[q]
                    if member[l] and pd_[q] <= r_c:
                        for jj in range(dptr[l], dptr[l + 1]):
                            p = dp[jj]
                            if src[p] < 0:
                                heard_p[nh] = p
                                nh += 1
                                best[p] = pd_[q]
                                src[p] = l
                            elif pd_[q] < best[p]:
                                best[p] = pd_[q]
                                src[p] = l
                if nh > 1:
                    heard_p[:nh] = np.sort(heard_p[:nh])
            if m + P > cap:
                cap = 2 * (m + P)
                tp2, txy2 = np.empty(cap, dtype=np.int64), np.empty((cap, 2))
                tp2[:m] = tp[:m]
                txy2[:m] = txy[:m]
                tp, txy = tp2, txy2
            if dense:
                # measured[l, p] = x^p + sigma_p eps[l, p], relayed from the source l
                # the (N, P) memory seen as (N * P,): entry k * P + p
                for p in range(P):
                    e = k * P + p
                    o_al_pos[b, e, 0] = al_pos[b, e, 0]
                    o_al_pos[b, e, 1] = al_pos[b, e, 1]
                    o_al_ttl[b, e] = max(al_ttl[b, e] - dt, 0.0)
                for i in range(nh):
                    p = heard_p[i]
                    l = src[p]
                    e = k * P + p
                    o_al_pos[b, e, 0] = xp[p, 0] + sig_p * noise[o_thr + 2 * (l * P + p)]
                    o_al_pos[b, e, 1] = xp[p, 1] + sig_p * noise[o_thr + 2 * (l * P + p) + 1]
                    o_al_ttl[b, e] = t_alarm
                if act[k]:
                    for p in range(P):
                        e = k * P + p
                        if src[p] >= 0 or o_al_ttl[b, e] > _TINY:
                            tp[m] = p
                            txy[m, 0] = o_al_pos[b, e, 0]
                            txy[m, 1] = o_al_pos[b, e, 1]
                            m += 1
            else:
                # merge the old entries of k (ascending p) with what k hears now
                i, q = 0, kptr[k]
                while i < nh or q < kptr[k + 1]:
                    p_new = heard_p[i] if i < nh else P
                    p_old = al_key[b, q] - k * P if q < kptr[k + 1] else P
                    if p_new <= p_old:
                        p = p_new
                        l = src[p]
                        jdet = dptr[l]  # rank of the detection (l, p): its noise
                        while dp[jdet] != p:
                            jdet += 1
                        px = xp[p, 0] + sig_p * noise[o_thr + 2 * jdet]
                        py = xp[p, 1] + sig_p * noise[o_thr + 2 * jdet + 1]
                        ttl = t_alarm
                        i += 1
                        if p_old == p_new:
                            q += 1
                    else:
                        p = p_old
                        px, py = al_pos[b, q, 0], al_pos[b, q, 1]
                        ttl = max(al_ttl[b, q] - dt, 0.0)
                        q += 1
                    if ttl > _TINY or p == p_new:
                        o_al_key[b, n_new] = k * P + p
                        o_al_pos[b, n_new, 0] = px
                        o_al_pos[b, n_new, 1] = py
                        o_al_ttl[b, n_new] = ttl
                        n_new += 1
                        if act[k]:
                            tp[m] = p
                            txy[m, 0] = px
                            txy[m, 1] = py
                            m += 1
            for i in range(nh):
                src[heard_p[i]] = -1
                best[heard_p[i]] = np.inf
            tptr[k + 1] = m
        if not dense:
            o_count[b] = n_new
            for i in range(n_new, o_al_key.shape[1]):
                o_al_key[b, i] = -1

        # --- prey: behave (§4.4-4.7) -------------------------------------------------
        r = prm[F_R]
        lam, beta, gam, vmax = prm[F_LAM], prm[F_BETA], prm[F_GAM], prm[F_VMAX]
        edge = prm[F_ARENA] + prm[F_BAND]
        for k in range(N):
            if not alive[b, k]:
                o_v[b, k, 0], o_v[b, k, 1] = 0.0, 0.0
                continue
            # separation s_k (summed) and spacing delta_k (averaged)
            sx, sy, tx, ty = 0.0, 0.0, 0.0, 0.0
            cnt = 0
            for q in range(ptr[k], ptr[k + 1]):
                l = idx[q]
                if l == k:
                    continue
                d = pd_[q]
                # u(x_l - x_k), the difference recomputed as _prey_pairs did
                dx, dy = x[l, 0] - x[k, 0], x[l, 1] - x[k, 1]
                ux, uy = (dx / d, dy / d) if d > 0 else (0.0, 0.0)
                if d < r:
                    vx_, vy_ = _tie(k, l) if d == 0 else (ux, uy)
                    sx += (r - d) * vx_
                    sy += (r - d) * vy_
                if member[k] and member[l] and d <= r_c:
                    tx += (d - r) * ux
                    ty += (d - r) * uy
                    cnt += 1
            sx, sy = -sx, -sy
            if cnt > 0:
                tx, ty = tx / cnt, ty / cnt
            else:
                tx, ty = 0.0, 0.0
            pushx, pushy = tx + sx, ty + sy
            if escaped[b, k] and hunting:
                # hover in the band outside the arena (§4.7)
                hx, hy = min(max(x[k, 0], -edge), edge), min(max(x[k, 1], -edge), edge)
                if abs(x[k, 1]) > abs(x[k, 0]):
                    hy = _sign(x[k, 1]) * edge
                else:
                    hx = _sign(x[k, 0]) * edge
                zx, zy = _sat(hx - x[k, 0], hy - x[k, 1])
                vx, vy = _clip(lam * zx + gam * sx, lam * zy + gam * sy, vmax)
            elif tptr[k + 1] > tptr[k]:
                # evasion from every live threat, to the fountain side (§4.6)
                ex, ey = 0.0, 0.0
                dmin = np.inf
                pnear = 0
                for q in range(tptr[k], tptr[k + 1]):
                    ax, ay = x[k, 0] - txy[q, 0], x[k, 1] - txy[q, 1]
                    d = math.sqrt(ax * ax + ay * ay)
                    if d > 0:
                        wgt = 1.0 / d
                        ex += wgt * (ax / d)
                        ey += wgt * (ay / d)
                    if d < dmin:
                        dmin = d
                        pnear = tp[q]
                vnx, vny = vel[b, N + pnear, 0], vel[b, N + pnear, 1]
                c = _sign(vnx * ey - vny * ex)
                ec = prm[F_ETA] * c
                ux, uy = _unit(ex + ec * (-ey), ey + ec * ex)
                vx, vy = _clip(prm[F_LAME] * ux + gam * pushx,
                               prm[F_LAME] * uy + gam * pushy, vmax)
            else:
                zx, zy = _sat(o_w[b, k, 0] - x[k, 0], o_w[b, k, 1] - x[k, 1])
                vx = lam * zx + beta * o_vg[b, k, 0] + gam * pushx
                vy = lam * zy + beta * o_vg[b, k, 1] + gam * pushy
                vx, vy = _clip(vx, vy, vmax)
            o_v[b, k, 0], o_v[b, k, 1] = vx, vy

        # --- predators: centre of gravity (§5.2) -------------------------------------
        sig_g = prm[F_SIGG]
        nvis = 0
        for j in range(sidx.shape[0]):
            if sflag[j] & 1:
                nvis += 1
        vptr = np.zeros(P + 1, dtype=np.int64)
        vn = np.empty(max(nvis, 1), dtype=np.int64)
        vmx = np.empty(max(nvis, 1))
        vmy = np.empty(max(nvis, 1))
        o_meas = o_thr + (2 * N * P if dense else 2 * n_det)
        m = 0
        for p in range(P):
            for j in range(sptr[p], sptr[p + 1]):
                if sflag[j] & 1:
                    n = sidx[j]
                    off = o_meas + 2 * (p * N + n) if dense else o_meas + 2 * m
                    vn[m] = n
                    vmx[m] = x[n, 0] + sig_g * noise[off]
                    vmy[m] = x[n, 1] + sig_g * noise[off + 1]
                    m += 1
            vptr[p + 1] = m
        seen = np.empty(P, dtype=np.bool_)
        psi = np.empty((P, 2))
        mug = prm[F_MUG]
        for p in range(P):
            seen[p] = vptr[p + 1] > vptr[p]
            gx, gy = xg[b, p, 0], xg[b, p, 1]
            if seen[p]:
                s0, s1 = 0.0, 0.0
                for j in range(vptr[p], vptr[p + 1]):
                    s0 += vmx[j]
                    s1 += vmy[j]
                cnt = vptr[p + 1] - vptr[p]
                qx, qy = s0 / cnt, s1 / cnt
                psi[p, 0] = gx + mug * (qx - gx)
                psi[p, 1] = gy + mug * (qy - gy)
            else:
                psi[p, 0], psi[p, 1] = gx, gy
        # predator graphs: all pairs (P is small)
        distp = np.empty((P, P))
        for i in range(P):
            for j in range(P):
                dx = xp[j, 0] - xp[i, 0]
                dy = xp[j, 1] - xp[i, 1]
                distp[i, j] = math.sqrt(dx * dx + dy * dy)
        r_comm = prm[F_RCOMM]
        rule = iprm[I_WPRED]
        npk = np.zeros(P)
        totp = np.zeros(P)
        for k in range(P):
            for l in range(P):
                if distp[l, k] <= r_comm:
                    npk[k] += 1.0
        for k in range(P):
            for l in range(P):
                if distp[l, k] <= r_comm:
                    totp[k] += npk[l]
        for k in range(P):
            s = 0.0
            for l in range(P):
                if l != k and distp[l, k] <= r_comm:
                    s += _weights(rule, npk[k], npk[l], totp[k])
            akk = 1.0 - s if rule == 1 else _weights(rule, npk[k], npk[k], totp[k])
            s0, s1 = 0.0, 0.0
            for l in range(P):
                if l == k:
                    av = akk
                elif distp[l, k] <= r_comm:
                    av = _weights(rule, npk[k], npk[l], totp[k])
                else:
                    continue
                if av != 0.0:
                    s0 += av * psi[l, 0]
                    s1 += av * psi[l, 1]
            o_xg[b, k, 0], o_xg[b, k, 1] = s0, s1
        xgn = o_xg[b]

        # --- predators: state machine (§5.5, predators.transition) -------------------
        vg_ = np.empty(max(nvis, 1))   # prey_g: measured distance from x^g_l
        vd_ = np.empty(max(nvis, 1))   # prey_d: measured distance from x^p_l
        for p in range(P):
            for j in range(vptr[p], vptr[p + 1]):
                vg_[j] = _norm(vmx[j] - xgn[p, 0], vmy[j] - xgn[p, 1])
                vd_[j] = _norm(vmx[j] - xp[p, 0], vmy[j] - xp[p, 1])
        visible_any = nvis > 0
        tb = t[b]
        dist_g = np.empty(P)
        for p in range(P):
            dist_g[p] = _norm(xgn[p, 0] - xp[p, 0], xgn[p, 1] - xp[p, 1])
        attack_done = False
        for p in range(P):
            if mode[b, p] == 3:
                tg = target[b, p] >= 0 and not act[max(target[b, p], 0)]
                if kills[b, p] > 0 or tg or tb - t_entered[b, p] >= prm[F_TATT] - _TINY:
                    attack_done = True
        new = np.empty(P, dtype=np.int8)
        dwell = np.empty(P, dtype=np.bool_)
        trp = np.empty(P, dtype=np.int64)
        r_g, r2 = prm[F_RG], prm[F_R2]
        for p in range(P):
            old = mode[b, p]
            dw = (tb - t_entered[b, p]) >= prm[F_TDWELL] - 1e-9
            tr = trap[b, p]
            trp[p] = tr
            trap_gone = tr >= 0 and not act[max(tr, 0)]
            # prey_g of the trapped outlier (inf if unseen)
            tg = np.inf
            j = _find(vn, vptr[p], vptr[p + 1], max(tr, 0))
            if j >= 0:
                tg = vg_[j]
            nw = 0 if (attack_done and old != 4) else old
            if nw == 2 and (trap_gone or (dw and tg <= r_g)):
                nw = 1
            dw = dw and nw == old
            if nw == 0 and dw and dist_g[p] <= prm[F_R1]:
                nw = 1
            dw = dw and nw == old
            if nw != 4 and nw != 0 and dw and dist_g[p] > prm[F_RLOST]:
                nw = 0
            dw = dw and nw == old
            new[p] = nw
            dwell[p] = dw
        # S1 -> S2: the farthest outlier not yet trapped goes to its nearest free predator
        taken = np.zeros(N + 1, dtype=np.bool_)
        for p in range(P):
            taken[trp[p] if new[p] == 2 else N] = True
        lim = 1.5 * r2
        score = np.full(N, -np.inf)
        for p in range(P):
            if new[p] == 1 and dwell[p]:
                for j in range(vptr[p], vptr[p + 1]):
                    n = vn[j]
                    if vg_[j] > r_g and vd_[j] <= lim and not taken[n]:
                        if vg_[j] > score[n]:
                            score[n] = vg_[j]
        prey_star = 0
        for n in range(N):
            if score[n] > score[prey_star]:
                prey_star = n
        if np.isfinite(score[prey_star]):
            dbest = np.inf
            trapper = 0
            for p in range(P):
                if new[p] == 1 and dwell[p]:
                    j = _find(vn, vptr[p], vptr[p + 1], prey_star)
                    if j >= 0 and vg_[j] > r_g and vd_[j] <= lim and vd_[j] < dbest:
                        dbest = vd_[j]
                        trapper = p
            new[trapper] = 2
            trp[trapper] = prey_star
        # S1 -> S3 by turns: nobody traps or attacks, every predator on a closed ring
        turn = rr[b] % P
        go = visible_any and dwell[turn]
        for p in range(P):
            go = go and new[p] == 1 and abs(dist_g[p] - r2) <= prm[F_RING]
        if go:
            new[turn] = 3
        o_rr[b] = rr[b] + (1 if go else 0)
        o_attacks[b] = attacks[b] + (1 if go else 0)
        for p in range(P):
            nw = new[p] if visible_any else 4
            entered = nw != mode[b, p]
            o_mode[b, p] = nw
            o_t_entered[b, p] = tb if entered else t_entered[b, p]
            if entered and nw == 1:
                # encircle direction c2 (predators.encircle_direction)
                fx, fy = xgn[p, 0] - xp[p, 0], xgn[p, 1] - xp[p, 1]
                left, right = 0, 0
                for j in range(P):
                    rx, ry = xp[j, 0] - xp[p, 0], xp[j, 1] - xp[p, 1]
                    side = fx * ry - fy * rx
                    if side > 0:
                        left += 1
                    elif side < 0:
                        right += 1
                tie = 1.0 if noise[o_tie + p] >= 0 else -1.0
                o_c2[b, p] = 1.0 if right < left else (-1.0 if left < right else tie)
            else:
                o_c2[b, p] = c2[b, p]
            o_trap[b, p] = trp[p] if nw == 2 else -1

        # --- predators: node of interest (§5.3, paper eq. 3) -------------------------
        nup, smooth = prm[F_NUP], prm[F_VWS]
        for p in range(P):
            nw = o_mode[b, p]
            if seen[p] and nw != 4:
                if nw == 2:
                    tgt = o_trap[b, p]
                elif nw == 3:       # nearest visible prey
                    tgt, dbest = vn[vptr[p]], np.inf
                    for j in range(vptr[p], vptr[p + 1]):
                        if vd_[j] < dbest:
                            dbest, tgt = vd_[j], vn[j]
                else:               # farthest visible prey from x^g
                    tgt, gbest = vn[vptr[p]], -np.inf
                    for j in range(vptr[p], vptr[p + 1]):
                        if vg_[j] > gbest:
                            gbest, tgt = vg_[j], vn[j]
                    # argmax over all prey: an unseen prey of lower index ties at -inf
                    if gbest == -np.inf:
                        tgt = 0
            else:
                tgt = -1
            o_target[b, p] = tgt
            ox, oy = wp[b, p, 0], wp[b, p, 1]
            if tgt < 0:
                o_wp[b, p, 0], o_wp[b, p, 1] = ox, oy
                o_vw[b, p, 0], o_vw[b, p, 1] = 0.0, 0.0
                continue
            dtx, dty = x[tgt, 0] - xp[p, 0], x[tgt, 1] - xp[p, 1]
            dm = _norm(dtx, dty) + prm[F_SIGD] * noise[o_d + p]
            ux, uy = _unit(dtx, dty)
            ux, uy = _unit(ux + prm[F_SIGU] * noise[o_u + 2 * p],
                           uy + prm[F_SIGU] * noise[o_u + 2 * p + 1])
            qx, qy = xp[p, 0] + dm * ux, xp[p, 1] + dm * uy
            if tgt != target[b, p]:
                nx_, ny_ = qx, qy
                o_vw[b, p, 0], o_vw[b, p, 1] = 0.0, 0.0
            else:
                if iprm[I_EST] == 0:   # q-lms
                    nx_, ny_ = ox + nup * (qx - ox), oy + nup * (qy - oy)
                else:                  # eq. 3
                    err = dm - (ux * (ox - xp[p, 0]) + uy * (oy - xp[p, 1]))
                    nx_, ny_ = ox + nup * (ux * err), oy + nup * (uy * err)
                o_vw[b, p, 0] = vw[b, p, 0] + smooth * ((nx_ - ox) / dt - vw[b, p, 0])
                o_vw[b, p, 1] = vw[b, p, 1] + smooth * ((ny_ - oy) / dt - vw[b, p, 1])
            o_wp[b, p, 0], o_wp[b, p, 1] = nx_, ny_

        # --- predators: behave (§5.1, §5.4, predators.desired_direction) -------------
        r_p, r_sep = prm[F_RP], prm[F_RSEP]
        for p in range(P):
            nw = o_mode[b, p]
            px, py = xp[p, 0], xp[p, 1]
            gx, gy = xgn[p, 0], xgn[p, 1]
            wx, wy = o_wp[b, p, 0], o_wp[b, p, 1]
            if nw == 0:
                vdx, vdy = _unit(gx - px, gy - py)
            elif nw == 1:
                ox, oy = px - gx, py - gy
                rr_ = _norm(ox, oy)
                a1x, a1y = _unit(-oy, ox)
                a2x, a2y = _unit(ox, oy)
                cc = o_c2[b, p]
                kr = prm[F_KRAD] * (r2 - rr_)
                vdx, vdy = _unit(cc * a1x + kr * a2x, cc * a1y + kr * a2y)
            elif nw == 2:
                zx, zy = wx - px, wy - py
                dz = _norm(zx, zy)
                c3 = -1.0 if ((px - wx) * (wy - gy) - (py - wy) * (wx - gx)) > 0 else 1.0
                if dz > 1.5 * prm[F_R3]:
                    vdx, vdy = _unit(zx, zy)
                elif dz < prm[F_R3]:
                    vdx, vdy = _unit(zx, zy)
                    vdx, vdy = -vdx, -vdy
                else:
                    ux, uy = _unit(-zy, zx)
                    vdx, vdy = c3 * ux, c3 * uy
            elif nw == 3:
                vdx, vdy = _unit(wx + dt * o_vw[b, p, 0] - px, wy + dt * o_vw[b, p, 1] - py)
            else:
                vdx, vdy = _sat(home[b, p, 0] - px, home[b, p, 1] - py)
            # spacing delta^p over M_l and separation s^p
            tx, ty, sx, sy = 0.0, 0.0, 0.0, 0.0
            cnt = 0
            for l in range(P):
                if l == p:
                    continue
                dx, dy = xp[l, 0] - px, xp[l, 1] - py
                d = distp[p, l]
                ux, uy = (dx / d, dy / d) if d > 0 else (0.0, 0.0)
                if d <= r_p:
                    tx += (d - r_p) * ux
                    ty += (d - r_p) * uy
                    cnt += 1
                if d < r_sep:
                    vx_, vy_ = _tie(p, l) if d == 0 else (ux, uy)
                    sx += (r_sep - d) * vx_
                    sy += (r_sep - d) * vy_
            if cnt > 0:
                tx, ty = tx / cnt, ty / cnt
            else:
                tx, ty = 0.0, 0.0
            sx, sy = -sx, -sy
            if nw == 4:
                spx, spy = 0.0, 0.0
            else:
                spx, spy = prm[F_GAMP] * tx, prm[F_GAMP] * ty
            vx = prm[F_LAMP] * vdx + spx + prm[F_GSEP] * sx
            vy = prm[F_LAMP] * vdy + spy + prm[F_GSEP] * sy
            o_v[b, N + p, 0], o_v[b, N + p, 1] = _clip(vx, vy, prm[F_VMAXP])

    @njit(cache=True, nogil=True)
    def _decide_range(b0, b1, use_cells, prm, iprm, rng, N, P, done, *arrays):
        # the dense backend: each episode draws the reference's noise layout, in its
        # own stream, then decides
        pos, alive, escaped = arrays[0], arrays[2], arrays[3]
        noise = np.empty(2 * N + 4 * N * P + 4 * P)
        for b in range(b0, b1):
            if not done[b]:
                streams.fill(rng, b, noise, 0, noise.shape[0])
                ptr, idx, pd_, sptr, sidx, sflag, n_det = _structures(
                    use_cells, prm, pos[b, :N], alive[b], escaped[b], pos[b, N:])
                _decide_one(b, True, prm, iprm, noise, 0, N, P, ptr, idx, pd_,
                            sptr, sidx, sflag, n_det, *arrays)

    @njit(cache=True)
    def _decide_with(b, prm, iprm, noise, noff, N, P, ptr, idx, pd_, sptr, sidx,
                     sflag, n_det, *arrays):
        _decide_one(b, False, prm, iprm, noise, noff[b], N, P, ptr, idx, pd_, sptr,
                    sidx, sflag, n_det, *arrays)

    # --- advance: move, kills, events (engine.advance) ----------------------------------

    @njit(cache=True)
    def _law(kind, g1, g2, g3, x_e, y_e, th_e, v_d, om_d):
        if kind == 2:    # Jiang-Nijmeijer
            u1 = v_d * math.cos(th_e) + g1 * x_e
            u2 = om_d + g2 * v_d * y_e * _sinc(th_e) + g3 * th_e
        elif kind == 1:  # Kanayama
            u1 = v_d * math.cos(th_e) + g1 * x_e
            u2 = om_d + v_d * (g2 * y_e + g3 * math.sin(th_e))
        else:            # the paper's eqs. 5, 6, 10, regularised
            u2 = g1 * th_e + om_d
            den = u2 * u2 + g3 * g3
            inv = u2 / den if den > 0.0 else 0.0
            psi = v_d * math.sin(th_e) * inv + u2 * y_e
            chi = x_e - psi
            u1 = v_d * math.cos(th_e) - v_d * u2 * math.sin(th_e) + u2 * u2 * x_e + g2 * chi
        return u1, u2

    @njit(cache=True)
    def _arc(px, py, th, u1, u2, h):
        half = 0.5 * u2 * h
        chord = u1 * h * _sinc(half)
        phi = th + half
        return px + chord * math.cos(phi), py + chord * math.sin(phi), _wrap(th + u2 * h)

    @njit(cache=True)
    def _rk4(px, py, th, u1, u2, h):
        k1x, k1y = u1 * math.cos(th), u1 * math.sin(th)
        t2 = th + 0.5 * h * u2
        k2x, k2y = u1 * math.cos(t2), u1 * math.sin(t2)
        k3x, k3y = k2x, k2y
        t4 = th + h * u2
        k4x, k4y = u1 * math.cos(t4), u1 * math.sin(t4)
        c = h / 6.0
        dx = c * (k1x + 2.0 * k2x + 2.0 * k3x + k4x)
        dy = c * (k1y + 2.0 * k2y + 2.0 * k3y + k4y)
        dth = c * (u2 + 2.0 * u2 + 2.0 * u2 + u2)
        return px + dx, py + dy, _wrap(th + dth)

    @njit(cache=True)
    def _seg(p0x, p0y, p1x, p1y, q0x, q0y, q1x, q1y):
        # geometry.segment_distance
        d0x, d0y = q0x - p0x, q0y - p0y
        ddx, ddy = (q1x - p1x) - d0x, (q1y - p1y) - d0y
        a = ddx * ddx + ddy * ddy
        s = -(d0x * ddx + d0y * ddy) / a if a > 0 else 0.0
        s = min(max(s, 0.0), 1.0)
        ex, ey = d0x + s * ddx, d0y + s * ddy
        return math.sqrt(ex * ex + ey * ey)

    @njit(cache=True)
    def _advance_one(b, unicycle, use_cells, prm, iprm, N, P, pos, theta, theta_d_prev,
                     alive, escaped, active, v_cmd, v_d, head, raw_mask, raw_u,
                     has_raw, home, track_sq, track_n, kill_time, killer, escape_time,
                     steps, o_pos, o_theta, o_theta_d, o_err_pos, o_err_head, o_track_sq,
                     o_track_n, o_alive, o_escaped, o_kill_time, o_killer, o_escape_time,
                     o_kills, o_end, o_done, o_t, o_steps, o_vel, o_vel_cmd, o_turn):
        M = N + P
        dt = prm[F_DT]
        movable = np.empty(M, dtype=np.bool_)  # dead prey stay put
        for i in range(M):
            movable[i] = i >= N or alive[b, i]
        x0 = pos[b, :N]
        # kill candidates: active prey within reach of each predator over the step
        grid = _grid(use_cells, x0, active[b], prm[F_RNB])
        buf = np.empty(N, dtype=np.int64)
        cptr = np.zeros(P + 1, dtype=np.int64)
        cap = 16
        cn = np.empty(cap, dtype=np.int64)
        rad = prm[F_RKILL] + prm[F_REACH] * 1.000001 + 1e-9
        m = 0
        for p in range(P):
            cnt = _candidates(use_cells, active[b], grid, x0, pos[b, N + p, 0],
                              pos[b, N + p, 1], rad, buf)
            if m + cnt > cap:
                cap = 2 * (m + cnt)
                c2_ = np.empty(cap, dtype=np.int64)
                c2_[:m] = cn[:m]
                cn = c2_
            for j in range(cnt):
                n = buf[j]
                dx = pos[b, N + p, 0] - x0[n, 0]
                dy = pos[b, N + p, 1] - x0[n, 1]
                if not use_cells or math.sqrt(dx * dx + dy * dy) <= rad:
                    cn[m] = n
                    m += 1
            cptr[p + 1] = m
        kd = np.full(max(m, 1), np.inf)
        if not unicycle:
            for i in range(M):
                vx, vy = v_cmd[b, i, 0], v_cmd[b, i, 1]
                o_pos[b, i, 0] = pos[b, i, 0] + dt * vx
                o_pos[b, i, 1] = pos[b, i, 1] + dt * vy
                o_err_pos[b, i], o_err_head[b, i] = 0.0, 0.0
                o_track_sq[b, i, 0], o_track_sq[b, i, 1] = track_sq[b, i, 0], track_sq[b, i, 1]
                o_track_n[b, i] = track_n[b, i]
                # the heading turns to the velocity's (numpy's arctan2, after the kernel)
                o_theta[b, i] = theta[b, i]
                o_turn[b, i] = math.sqrt(vx * vx + vy * vy) > prm[F_VEPS]
            for p in range(P):
                for j in range(cptr[p], cptr[p + 1]):
                    n = cn[j]
                    kd[j] = _seg(pos[b, n, 0], pos[b, n, 1], o_pos[b, n, 0], o_pos[b, n, 1],
                                 pos[b, N + p, 0], pos[b, N + p, 1], o_pos[b, N + p, 0],
                                 o_pos[b, N + p, 1])
        else:
            nsub = iprm[I_NSUB]
            h = dt / nsub
            om = prm[F_OMAX]
            cur = np.empty((M, 3))
            nxt = np.empty((M, 3))
            thd = np.empty(M)
            omd = np.empty(M)
            sq = np.zeros((M, 2))
            for i in range(M):
                cur[i, 0], cur[i, 1], cur[i, 2] = pos[b, i, 0], pos[b, i, 1], theta[b, i]
                th = head[b, i] if not v_d[b, i] < prm[F_VEPS] else theta_d_prev[b, i]
                thd[i] = _wrap(th)
                omd[i] = _wrap(thd[i] - theta_d_prev[b, i]) / dt
            for jsub in range(nsub):
                s = jsub * h
                for i in range(M):
                    prey = i < N
                    # re-anchored reference (MODEL.md §2 DECISION)
                    rx, ry, rth = _arc(pos[b, i, 0], pos[b, i, 1], thd[i], v_d[b, i], omd[i], s)
                    th = cur[i, 2]
                    c, sn = math.cos(th), math.sin(th)
                    dx, dy = rx - cur[i, 0], ry - cur[i, 1]
                    x_e = c * dx + sn * dy
                    y_e = -sn * dx + c * dy
                    th_e = _wrap(rth - th)
                    if prey:
                        u1, u2 = _law(iprm[I_KPREY], prm[F_G1P], prm[F_G2P], prm[F_G3P],
                                      x_e, y_e, th_e, v_d[b, i], omd[i])
                    else:
                        u1, u2 = _law(iprm[I_KPRED], prm[F_G1Q], prm[F_G2Q], prm[F_G3Q],
                                      x_e, y_e, th_e, v_d[b, i], omd[i])
                    if has_raw and raw_mask[b, i]:
                        u1, u2 = raw_u[b, i, 0], raw_u[b, i, 1]
                    u1max = prm[F_U1P] if prey else prm[F_U1Q]
                    u1 = min(max(u1, 0.0), u1max)
                    u2 = min(max(u2, -om), om)
                    if not movable[i]:
                        u1, u2 = 0.0, 0.0
                    if iprm[I_INTEG] == 0:
                        nxt[i, 0], nxt[i, 1], nxt[i, 2] = _arc(cur[i, 0], cur[i, 1], th, u1, u2, h)
                    else:
                        nxt[i, 0], nxt[i, 1], nxt[i, 2] = _rk4(cur[i, 0], cur[i, 1], th, u1, u2, h)
                    if movable[i]:
                        sq[i, 0] += x_e * x_e + y_e * y_e
                        sq[i, 1] += th_e * th_e
                for p in range(P):
                    for j in range(cptr[p], cptr[p + 1]):
                        n = cn[j]
                        d = _seg(cur[n, 0], cur[n, 1], nxt[n, 0], nxt[n, 1], cur[N + p, 0],
                                 cur[N + p, 1], nxt[N + p, 0], nxt[N + p, 1])
                        kd[j] = min(kd[j], d)
                cur, nxt = nxt, cur
            for i in range(M):
                o_pos[b, i, 0], o_pos[b, i, 1], o_theta[b, i] = cur[i, 0], cur[i, 1], cur[i, 2]
                o_theta_d[b, i] = thd[i]
                o_err_pos[b, i] = math.sqrt(sq[i, 0] / nsub)
                o_err_head[b, i] = math.sqrt(sq[i, 1] / nsub)
                o_track_sq[b, i, 0] = track_sq[b, i, 0] + sq[i, 0]
                o_track_sq[b, i, 1] = track_sq[b, i, 1] + sq[i, 1]
                o_track_n[b, i] = track_n[b, i] + (float(nsub) if movable[i] else 0.0)
        # --- kills (§4.7): least distance along the path, first predator on ties -----
        best = np.full(N, np.inf)
        who = np.zeros(N, dtype=np.int64)
        for p in range(P):
            for j in range(cptr[p], cptr[p + 1]):
                n = cn[j]
                if kd[j] < best[n]:
                    best[n] = kd[j]
                    who[n] = p
        for p in range(P):
            o_kills[b, p] = 0
        # np.round((steps + 1) * dt, 10): no drift from summing dt (engine.advance)
        tn = np.rint((steps[b] + 1) * dt * 1e10) / 1e10
        arena = prm[F_ARENA]
        any_active = False
        food_ok = True
        fx, fy = prm[F_FOODX], prm[F_FOODY]
        for k in range(N):
            killed = active[b, k] and best[k] <= prm[F_RKILL]
            al = alive[b, k] and not killed
            o_alive[b, k] = al
            if killed:
                o_kill_time[b, k] = tn
                o_killer[b, k] = who[k]
                o_kills[b, who[k]] += 1
            else:
                o_kill_time[b, k] = kill_time[b, k]
                o_killer[b, k] = killer[b, k]
            out = abs(o_pos[b, k, 0]) > arena or abs(o_pos[b, k, 1]) > arena
            now = al and not escaped[b, k] and out
            o_escaped[b, k] = escaped[b, k] or now
            o_escape_time[b, k] = tn if now else escape_time[b, k]
            any_active = any_active or (al and not o_escaped[b, k])
            if al and not _norm(o_pos[b, k, 0] - fx, o_pos[b, k, 1] - fy) <= prm[F_FOODTOL]:
                food_ok = False
        home_ok = True
        for p in range(P):
            if not _norm(o_pos[b, N + p, 0] - home[b, p, 0],
                         o_pos[b, N + p, 1] - home[b, p, 1]) <= prm[F_HOMETOL]:
                home_ok = False
        if not any_active and home_ok and food_ok:
            o_end[b] = RESOLVED
        elif tn >= prm[F_TMAX] - _TINY:
            o_end[b] = T_MAX
        else:
            o_end[b] = RUNNING
        o_done[b] = o_end[b] != RUNNING
        o_t[b] = tn
        o_steps[b] = steps[b] + 1
        for i in range(M):
            for c in range(2):
                o_vel[b, i, c] = (o_pos[b, i, c] - pos[b, i, c]) / dt
                o_vel_cmd[b, i, c] = v_cmd[b, i, c]

    @njit(cache=True, nogil=True)
    def _advance_range(b0, b1, unicycle, use_cells, prm, iprm, N, P, done, *arrays):
        for b in range(b0, b1):
            if not done[b]:
                _advance_one(b, unicycle, use_cells, prm, iprm, N, P, *arrays)

    @njit(cache=True, nogil=True)
    def _step_range(b0, b1, use_cells, prm, iprm, rng, N, P, done, *arrays):
        # decide then advance: the point-mass step needs no numpy in between (its
        # heading, numpy's arctan2, is set afterwards). arrays: _decided(...), then
        # _advance_one's arguments that _decided does not hold (kernels.step)
        dec, rest = arrays[:_N_DECIDED], arrays[_N_DECIDED:]
        pos, alive, escaped, home, v = dec[0], dec[2], dec[3], dec[18], dec[37]
        _decide_range(b0, b1, use_cells, prm, iprm, rng, N, P, done, *dec)
        active = np.empty(alive.shape, dtype=np.bool_)
        for b in range(b0, b1):
            for k in range(N):
                active[b, k] = alive[b, k] and not escaped[b, k]
        z2, zm, zr = np.zeros((1, 1)), np.zeros((1, 1), dtype=np.bool_), np.zeros((1, 1, 2))
        _advance_range(b0, b1, False, use_cells, prm, iprm, N, P, done, pos, rest[0],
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
    def _step_packed(b0, b1, use_cells, prm, iprm, rng, B, N, P, fa, ia, ca, sa, fb, ib, cb,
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
        _step_range(b0, b1, use_cells, prm, iprm, rng, N, P, done,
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


if numba is not None:

    @njit(cache=True)
    def _fill_ragged(rng, flat, off):
        for b in range(off.shape[0] - 1):
            streams.fill(rng, b, flat, off[b], off[b + 1] - off[b])


#: Skin [m] of the sparse backend's prey neighbour lists: the pairs within max(r_c, r) +
#: skin, of all prey, are listed once and filtered every step until some prey has moved
#: skin / 2 from where the list was made (Verlet lists; 0 turns them off). The pairs in
#: range, and so the results, are the same either way.
VERLET_SKIN = 1.0


def _sparse_structures(eng, b, use_cells, prm, x, alive, escaped, xp):
    """``_structures`` of episode ``b`` of a sparse engine, through its Verlet list."""
    if VERLET_SKIN <= 0:
        return _structures(use_cells, prm, x, alive, escaped, xp)
    lists = eng.__dict__.setdefault("_verlet", {})
    v = lists.get(b)
    if v is None or v[0].shape != x.shape or v[3] != VERLET_SKIN \
            or _moved_far(x, v[0], VERLET_SKIN / 2):
        R, everyone = prm[F_RNB] + VERLET_SKIN, np.ones(x.shape[0], dtype=bool)
        ptr, idx, _ = _prey_pairs(use_cells, _grid(use_cells, x, everyone, R), x, everyone, R)
        v = lists[b] = (x.copy(), ptr, idx, VERLET_SKIN)
    return _structures_listed(use_cells, prm, x, alive, escaped, xp, v[1], v[2])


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
    prm, iprm = eng._params
    mem = _outputs(st, _MEMORY[5:] + _MEMORY[:4 if dense else 2], out)
    v = np.zeros((B, N + P, 2))
    if dense:
        alarm, old = _dense_alarm(st, mem)
        _run(_decide_range, B, use_cells, prm, iprm, eng.streams, N, P, st.done,
             *_decided(st, mem, v, alarm, old, _NO_COUNT))
        _freeze(st.done, mem, st)
        return Decision(mem, v, st.alive & ~st.escaped)
    # the neighbour lists first: they fix how many normals each episode draws
    structs, sizes, bound = [None] * B, np.zeros(B, dtype=np.int64), np.zeros(B, np.int64)
    for b in np.flatnonzero(~st.done):
        S = _sparse_structures(eng, b, use_cells, prm, st.pos[b, :N], st.alive[b],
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
        _decide_with(int(b), prm, iprm, flat, noff, N, P, *structs[b], *arrays)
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
    prm, iprm = eng._params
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
    _run(_advance_range, B, unicycle, N > CELL_THRESHOLD, prm, iprm, N, P, st.done,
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
    prm, iprm = eng._params
    turn = _scratch(eng, st)
    _run(_step_packed, B, N > CELL_THRESHOLD, prm, iprm, eng.streams, B, N, P, *packed[0],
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
    prm, iprm = eng._params
    mem = _outputs(st, _MEMORY[5:] + _MEMORY[:4], out)
    o = _outputs(st, _MOVED, out)
    alarm, old = _dense_alarm(st, mem)
    turn = _scratch(eng, st)
    _run(_step_range, B, N > CELL_THRESHOLD, prm, iprm, eng.streams, N, P, st.done,
         *_decided(st, mem, o["vel_cmd"], alarm, old, _NO_COUNT), st.theta, st.theta_d,
         st.track_sq, st.track_n, st.kill_time, st.killer, st.escape_time, st.steps,
         *o.values(), turn)
    _freeze(st.done, mem, st)
    _finish(st, o, turn, False)
    return _result(st, o, mem, out)


if numba is not None:

    @njit(cache=True)
    def _init_xg(x, xp, r_sense, noise, noff, sigma_g, fallback, out):
        """x^g of the first measurements: mean of the noisy seen prey (engine.init)."""
        B, N, P = x.shape[0], x.shape[1], xp.shape[1]
        for b in range(B):
            m = noff[b] + 2 * N
            for p in range(P):
                s0, s1, cnt = 0.0, 0.0, 0
                for n in range(N):
                    dx, dy = xp[b, p, 0] - x[b, n, 0], xp[b, p, 1] - x[b, n, 1]
                    if math.sqrt(dx * dx + dy * dy) <= r_sense:
                        s0 += x[b, n, 0] + sigma_g * noise[m]
                        s1 += x[b, n, 1] + sigma_g * noise[m + 1]
                        m += 2
                        cnt += 1
                if cnt > 0:
                    out[b, p, 0], out[b, p, 1] = s0 / cnt, s1 / cnt
                else:
                    out[b, p, 0], out[b, p, 1] = fallback[b, 0], fallback[b, 1]

    @njit(cache=True)
    def _count_seen(x, xp, r_sense, out):
        B, N, P = x.shape[0], x.shape[1], xp.shape[1]
        for b in range(B):
            c = 0
            for p in range(P):
                for n in range(N):
                    dx, dy = xp[b, p, 0] - x[b, n, 0], xp[b, p, 1] - x[b, n, 1]
                    if math.sqrt(dx * dx + dy * dy) <= r_sense:
                        c += 1
            out[b] = c


def init_sparse(eng, st0):
    """Finish ``engine.init`` for the sparse backend: ``st0`` holds the start poses.

    The first food measurement and the first noisy view of the seen prey are drawn in one
    call per episode (``2 N + 2 * seen pairs`` normals); the alarm memory starts empty.
    """
    from .models import estimation
    cfg = eng.cfg
    pr, pd = cfg.prey, cfg.predators
    N, (B, P) = st0.n_prey, st0.mode.shape
    x, xp = st0.pos[:, :N], st0.pos[:, N:]
    seen = np.zeros(B, dtype=np.int64)
    _count_seen(x, xp, pd.r_sense, seen)
    flat, noff = _draw(eng, 2 * N + 2 * seen)
    food = np.asarray(cfg.food.position, dtype=float)
    eps = np.stack([flat[o:o + 2 * N] for o in noff]).reshape(B, N, 2)
    st0.w = estimation.noisy_target(food, x, pr.kappa, eps)
    xg = np.empty((B, P, 2))
    _init_xg(x, xp, pd.r_sense, flat, noff, pd.sigma_g, x.mean(axis=1), xg)
    st0.xg = xg
    st0.alarm_pos, st0.alarm_ttl = np.zeros((B, 1, 2)), np.zeros((B, 1))
    st0.alarm_key = np.full((B, 1), -1, dtype=np.int64)
    return st0
