"""How neighbours are found: all pairs, cell lists and Verlet lists.

The only part of the step that differs between backends. Whatever the search, the
lists it gives are the same and sorted by index (each row ascending), so every sum over
neighbours runs in the same order and the results are the same bit for bit: only the
cost changes. Where obstacles block sight (``occl``), the pairs whose line of sight one
cuts are left out of every list (:func:`visible_pairs`, :func:`visible_sensing`). All
pairs cost O(N^2) and win for small swarms; cell lists O(N) at a fixed
density; a Verlet list (the pairs within the radius plus a skin, kept until some prey
has moved half the skin) saves rebuilding the cells every step.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from ..models.events import in_play
from ..models.sensing import detects, sees
from ..models.obstacles import (BOX, CIRC, GINFO, GITEMS, GSTART, PPTR, VERT, hides_on,
                                bearing_bin, clear_around, shadows, sight_cut)


@njit(cache=True)
def cells(x, include, cs):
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
def candidates(use_cells, include, grid, x, px, py, rad, buf):
    """Included points possibly within ``rad`` of (px, py), in ``buf``; their count.

    A superset (the radius is padded): callers test the exact distance. Ascending
    without cells, by cell with them (``sort_small`` orders them).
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
    return cnt


@njit(cache=True)
def make_grid(use_cells, x, include, cs):
    if use_cells:
        return cells(x, include, cs)
    return 0.0, 0.0, 1.0, 1, 1, np.zeros(2, dtype=np.int64), np.zeros(1, dtype=np.int64)


@njit(cache=True)
def prey_pairs(use_cells, grid, x, alive, R):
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
    # without cells every prey's candidates are the same, all the alive: listed once
    n_all = 0 if use_cells else candidates(use_cells, alive, grid, x, 0.0, 0.0, R, buf)
    x0, y0, cs, nx, ny, start, items = grid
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
                cnt = n_all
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
def sense(use_cells, x, active, xp, r_d, r_sense):
    """Per predator, the active prey it sees or is detected by
    (:mod:`baitball.models.sensing`): CSR by predator, prey ascending, flags 1 seen, 2
    detects; and the number of detections.

    With cells, the predators go in a grid of their own and each prey, ascending,
    pushes itself onto the lists of the predators near it (two passes).
    """
    N, P = x.shape[0], xp.shape[0]
    rad = max(r_d, r_sense)
    rad2 = rad * rad * (1.0 + 1e-9)
    ptr = np.zeros(P + 1, dtype=np.int64)
    everyone = np.ones(P, dtype=np.bool_)
    pgrid = make_grid(use_cells, xp, everyone, rad)
    buf = np.empty(P, dtype=np.int64)
    n_det = 0
    idx = np.empty(0, dtype=np.int64)
    flags = np.empty(0, dtype=np.int8)
    fill = ptr[:-1].copy()
    # without cells every prey's candidates are all the predators: listed once
    n_all = 0 if use_cells else candidates(use_cells, everyone, pgrid, xp, 0.0, 0.0, rad, buf)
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
            cnt = candidates(use_cells, everyone, pgrid, xp, x[n, 0], x[n, 1], rad, buf) \
                if use_cells else n_all
            for j in range(cnt):
                p = buf[j]
                dx = xp[p, 0] - x[n, 0]
                dy = xp[p, 1] - x[n, 1]
                s2 = dx * dx + dy * dy
                if s2 > rad2:
                    continue
                d = math.sqrt(s2)
                f = 0
                if sees(d, r_sense):
                    f += 1
                if detects(d, r_d):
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
def visible_pairs(world, x, ptr, idx, dd):
    """The prey pairs (CSR, as :func:`prey_pairs`) whose line of sight no obstacle cuts
    (each pair tested from its lower index, so both ends agree)."""
    N = ptr.shape[0] - 1
    nptr = np.zeros(N + 1, dtype=np.int64)
    nidx, ndd = np.empty(idx.shape[0], dtype=np.int64), np.empty(idx.shape[0])
    circ, vert, pptr, box = world[CIRC], world[VERT], world[PPTR], world[BOX]
    g, start, items = world[GINFO], world[GSTART], world[GITEMS]
    # a pair is no longer than the list's radius: one end clear of obstacles that far
    # sees the other (most of a school, away from the obstacles)
    clear = np.empty(N, dtype=np.bool_)
    R = 0.0
    for q in range(dd.shape[0]):
        R = max(R, dd[q])
    clear_around(world, x, R, clear)
    m = 0
    for k in range(N):
        for q in range(ptr[k], ptr[k + 1]):
            l = idx[q]
            a, c = (k, l) if k < l else (l, k)
            if l == k or clear[k] or clear[l] or not sight_cut(
                    circ, vert, pptr, box, g, start, items, x[a, 0], x[a, 1], x[c, 0],
                    x[c, 1]):
                nidx[m], ndd[m] = l, dd[q]
                m += 1
        nptr[k + 1] = m
    return nptr, nidx[:m].copy(), ndd[:m].copy()


@njit(cache=True)
def visible_sensing(world, x, xp, sptr, sidx, sflag):
    """The sensing lists (as :func:`sense`) without the prey-predator pairs whose line of
    sight an obstacle cuts, and the number of detections left."""
    P = sptr.shape[0] - 1
    nptr = np.zeros(P + 1, dtype=np.int64)
    nidx, nflag = np.empty(sidx.shape[0], dtype=np.int64), np.empty(sidx.shape[0], np.int8)
    circ, vert, pptr, box = world[CIRC], world[VERT], world[PPTR], world[BOX]
    m, n_det = 0, 0
    for q in range(P):
        # the obstacles by bearing from the predator (shadows): a few tests a prey, not a
        # walk; the loop written out here (a call a pair, with its arrays, cost 2.5x it)
        bptr, bitems, near2 = shadows(world, xp[q, 0], xp[q, 1])
        nb = bptr.shape[0] - 1
        px, py = xp[q, 0], xp[q, 1]
        for j in range(sptr[q], sptr[q + 1]):
            n = sidx[j]
            ax, ay = x[n, 0], x[n, 1]
            d2 = (ax - px) * (ax - px) + (ay - py) * (ay - py)
            jb = bearing_bin(ax - px, ay - py, nb)
            cut = False
            for i in range(bptr[jb], bptr[jb + 1]):
                o = bitems[i]
                if near2[o] < d2 and hides_on(circ, vert, pptr, box, o, ax, ay, px, py):
                    cut = True
                    break
            if not cut:
                nidx[m], nflag[m] = n, sflag[j]
                n_det += sflag[j] >> 1
                m += 1
        nptr[q + 1] = m
    return nptr, nidx[:m].copy(), nflag[:m].copy(), n_det


@njit(cache=True)
def structures(use_cells, R, r_d, r_sense, x, alive, escaped, xp, world, occl):
    """The neighbour lists of one episode: prey pairs within max(r_c, r) and the
    prey each predator sees or is detected by (see prey_pairs, sense), without the
    pairs an obstacle hides when ``occl``."""
    act = in_play(alive, escaped)
    g = make_grid(use_cells, x, alive, R)
    ptr, idx, pd_ = prey_pairs(use_cells, g, x, alive, R)
    sptr, sidx, sflag, n_det = sense(use_cells, x, act, xp, r_d, r_sense)
    if occl:
        ptr, idx, pd_ = visible_pairs(world, x, ptr, idx, pd_)
        sptr, sidx, sflag, n_det = visible_sensing(world, x, xp, sptr, sidx, sflag)
    return ptr, idx, pd_, sptr, sidx, sflag, n_det


@njit(cache=True)
def structures_listed(use_cells, R, r_d, r_sense, x, alive, escaped, xp, vptr, vidx, world,
                      occl):
    """structures with the prey pairs filtered from a Verlet list (the same CSR)."""
    N = x.shape[0]
    R2 = R * R * (1.0 + 1e-9)
    ptr = np.zeros(N + 1, dtype=np.int64)
    idx, dd = np.empty(vidx.shape[0], dtype=np.int64), np.empty(vidx.shape[0])
    m = 0
    for k in range(N):
        if alive[k]:
            for q in range(vptr[k], vptr[k + 1]):  # ascending l, as prey_pairs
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
    sptr, sidx, sflag, n_det = sense(use_cells, x, in_play(alive, escaped), xp, r_d,
                                      r_sense)
    idx, dd = idx[:m].copy(), dd[:m].copy()
    if occl:
        ptr, idx, dd = visible_pairs(world, x, ptr, idx, dd)
        sptr, sidx, sflag, n_det = visible_sensing(world, x, xp, sptr, sidx, sflag)
    return ptr, idx, dd, sptr, sidx, sflag, n_det


@njit(cache=True)
def moved_far(x, x0, r):
    # has some point moved more than r since x0?
    for i in range(x.shape[0]):
        dx, dy = x[i, 0] - x0[i, 0], x[i, 1] - x0[i, 1]
        if dx * dx + dy * dy > r * r:
            return True
    return False

