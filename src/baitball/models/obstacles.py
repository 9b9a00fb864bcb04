"""Obstacles: distance, sight, avoidance and the no-penetration slide (compiled).

The paper's future work ("unstructured obstacles"), as docs/model.md §7 states it. The
world is a tuple of arrays (:func:`baitball.world.arrays`):

=======  ==========  ===================================================================
index    shape       meaning
=======  ==========  ===================================================================
CIRC     (C, 3)      discs: centre x, y and radius
VERT     (V, 2)      the polygons' vertices, each polygon counter-clockwise
PPTR     (Q + 1,)    polygon ``j``'s vertices are ``VERT[PPTR[j]:PPTR[j + 1]]``
BOX      (O, 4)      every obstacle's bounding box (x0, y0, x1, y1); discs first
GINFO    (5,)        the obstacle grid: x0, y0, cell size, nx, ny
GSTART   (nx ny + 1) CSR of the grid: the obstacles whose box, grown by the reach of
GITEMS   (K,)        avoidance, meets each cell (ascending)
PATH     (W, 2)      the food's path (waypoints) and, in PATHS, its length at each point
HULL     (H, 2)      each polygon's convex hull (counter-clockwise), what avoidance
HPTR     (Q + 1,)    steers around (:func:`avoid`)
BOUND    (O, 3)      a disc holding each obstacle (centre, radius): its shadow
=======  ==========  ===================================================================

Obstacle ``o`` is disc ``o`` when ``o < C``, else polygon ``o - C``. Every query finds
its obstacles through the grid: a point's cell lists every obstacle within the reach of
avoidance, and a segment walks the cells it crosses. With no obstacles every function
returns at once, so the obstacle-free model is today's bit for bit.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from .planar import PI, TWO_PI, clip, unit

CIRC, VERT, PPTR, BOX, GINFO, GSTART, GITEMS, PATH, PATHS, HULL, HPTR, BOUND = range(12)
#: Angular bins of a viewpoint's shadows (:func:`shadows`)
SHADOW_BINS = 1024
#: Slides of one move: a vehicle driven into a corner stops after this many
MAX_SLIDES = 4


@njit(cache=True)
def reach(r_avoid, dt, v_max, skin):
    """How far [m] the obstacle grid looks around each cell: the reach of avoidance, or
    the longest move of one step (``dt v_max``, ``v_max`` the faster group's) if longer,
    and the skin. Every obstacle this close to a cell is listed in it, so a point's cell
    holds all a query at it needs."""
    return max(r_avoid, dt * v_max) + skin


@njit(cache=True, inline="always")
def count(world):
    """Number of obstacles of the world."""
    return world[CIRC].shape[0] + world[PPTR].shape[0] - 1


@njit(cache=True)
def circle_surface(cx, cy, r, px, py):
    """Signed distance from ``p`` to the disc (negative inside) and the outward unit
    normal ``n`` at the nearest surface point: moving along ``n`` increases the distance."""
    dx, dy = px - cx, py - cy
    d = math.hypot(dx, dy)
    if d > 0:
        return d - r, dx / d, dy / d
    return -r, 1.0, 0.0


@njit(cache=True)
def polygon_surface(vert, a, b, px, py):
    """Signed distance from ``p`` to the polygon ``vert[a:b]`` (counter-clockwise;
    negative inside, by the even-odd rule) and the outward unit normal (as
    :func:`circle_surface`): the nearest edge's own normal when the nearest point lies
    within that edge, the direction from the nearest vertex otherwise."""
    best = np.inf
    inside = False
    qx, qy, ex, ey, sb = 0.0, 0.0, 1.0, 0.0, 0.0
    for i in range(a, b):
        j = i + 1 if i + 1 < b else a
        x0, y0, x1, y1 = vert[i, 0], vert[i, 1], vert[j, 0], vert[j, 1]
        if (y0 > py) != (y1 > py):
            if px < x0 + (py - y0) * (x1 - x0) / (y1 - y0):
                inside = not inside
        dx, dy = x1 - x0, y1 - y0
        L2 = dx * dx + dy * dy
        s = ((px - x0) * dx + (py - y0) * dy) / L2 if L2 > 0 else 0.0
        s = min(max(s, 0.0), 1.0)
        cx, cy = x0 + s * dx, y0 + s * dy
        dd = (px - cx) * (px - cx) + (py - cy) * (py - cy)
        if dd < best:
            best, qx, qy, ex, ey, sb = dd, cx, cy, dx, dy, s
    d = math.sqrt(best)
    if 0.0 < sb < 1.0 or d == 0.0:
        nx, ny = unit(ey, -ex)  # the edge's outward normal (counter-clockwise polygon)
    else:
        nx, ny = (px - qx) / d, (py - qy) / d
        if inside:
            nx, ny = -nx, -ny
    return (-d if inside else d), nx, ny


@njit(cache=True)
def _surface(circ, vert, ptr, o, px, py):
    # circle_surface or polygon_surface of obstacle o, its polygons' rings vert, ptr
    C = circ.shape[0]
    if o < C:
        return circle_surface(circ[o, 0], circ[o, 1], circ[o, 2], px, py)
    return polygon_surface(vert, ptr[o - C], ptr[o - C + 1], px, py)


@njit(cache=True)
def surface(world, o, px, py):
    """Signed distance and outward normal of ``p`` to obstacle ``o``."""
    return _surface(world[CIRC], world[VERT], world[PPTR], o, px, py)


@njit(cache=True)
def hull_surface(world, o, px, py):
    """Signed distance and outward normal of ``p`` to obstacle ``o``'s convex hull (the
    disc itself): the shape avoidance steers around, so that no pocket of a non-convex
    polygon holds a vehicle (docs/model.md §7)."""
    return _surface(world[CIRC], world[HULL], world[HPTR], o, px, py)


@njit(cache=True)
def _cell(world, px, py):
    # the grid cell holding p, or -1 outside the grid
    g = world[GINFO]
    i = int(math.floor((px - g[0]) / g[2]))
    j = int(math.floor((py - g[1]) / g[2]))
    nx, ny = int(g[3]), int(g[4])
    if i < 0 or j < 0 or i >= nx or j >= ny:
        return -1
    return i + nx * j


@njit(cache=True)
def clearance(world, px, py):
    """The least signed distance from ``p`` to the obstacles within the reach of avoidance
    (inf when none), with that obstacle's outward normal and index (-1 when none)."""
    best, bnx, bny, bo = np.inf, 0.0, 0.0, -1
    if count(world) == 0:
        return best, bnx, bny, bo
    c = _cell(world, px, py)
    if c < 0:
        return best, bnx, bny, bo
    start, items = world[GSTART], world[GITEMS]
    for q in range(start[c], start[c + 1]):
        o = items[q]
        d, nx, ny = surface(world, o, px, py)
        if d < best:
            best, bnx, bny, bo = d, nx, ny, o
    return best, bnx, bny, bo


@njit(cache=True)
def _segments_cross(ax, ay, bx, by, cx, cy, dx, dy):
    # do the closed segments ab and cd meet?
    d1 = (dx - cx) * (ay - cy) - (dy - cy) * (ax - cx)
    d2 = (dx - cx) * (by - cy) - (dy - cy) * (bx - cx)
    d3 = (bx - ax) * (cy - ay) - (by - ay) * (cx - ax)
    d4 = (bx - ax) * (dy - ay) - (by - ay) * (dx - ax)
    return (d1 * d2 <= 0.0) and (d3 * d4 <= 0.0) and not (d1 == 0.0 and d2 == 0.0
                                                         and d3 == 0.0 and d4 == 0.0)


@njit(cache=True)
def hides(world, o, ax, ay, bx, by):
    """Does obstacle ``o`` cut the line of sight from ``a`` to ``b`` (docs/model.md §7)?
    A disc does when the segment passes closer than its radius to the centre; a polygon
    when the segment meets one of its edges (the ends are outside every obstacle:
    vehicles never enter one)."""
    return hides_on(world[CIRC], world[VERT], world[PPTR], world[BOX], o, ax, ay, bx, by)


@njit(cache=True, inline="always")
def hides_on(circ, vert, ptr, box, o, ax, ay, bx, by):
    # hides on the world's arrays: a call with a tuple of eleven arrays costs their
    # reference counts, more than the test itself
    if max(ax, bx) < box[o, 0] or min(ax, bx) > box[o, 2] or max(ay, by) < box[o, 1] \
            or min(ay, by) > box[o, 3]:
        return False
    C = circ.shape[0]
    if o < C:
        cx, cy, r = circ[o, 0], circ[o, 1], circ[o, 2]
        dx, dy = bx - ax, by - ay
        L2 = dx * dx + dy * dy
        s = ((cx - ax) * dx + (cy - ay) * dy) / L2 if L2 > 0 else 0.0
        s = min(max(s, 0.0), 1.0)
        ex, ey = ax + s * dx - cx, ay + s * dy - cy
        return ex * ex + ey * ey < r * r
    a, b = ptr[o - C], ptr[o - C + 1]
    for i in range(a, b):
        j = i + 1 if i + 1 < b else a
        if _segments_cross(ax, ay, bx, by, vert[i, 0], vert[i, 1], vert[j, 0], vert[j, 1]):
            return True
    return False


@njit(cache=True)
def _clip(pk, qk, s0, s1):
    # one boundary of Liang-Barsky's clip: the interval [s0, s1] cut by pk s <= qk
    if pk == 0.0:
        return (s0, s1) if qk >= 0.0 else (1.0, 0.0)
    r = qk / pk
    return (max(s0, r), s1) if pk < 0.0 else (s0, min(s1, r))


@njit(cache=True)
def _clip_to_grid(g, ax, ay, bx, by):
    # the part [s0, s1] of the segment ab inside the grid's box (empty: s0 > s1)
    x0, y0 = g[0], g[1]
    x1, y1 = x0 + g[2] * g[3], y0 + g[2] * g[4]
    dx, dy = bx - ax, by - ay
    s0, s1 = _clip(-dx, ax - x0, 0.0, 1.0)
    s0, s1 = _clip(dx, x1 - ax, s0, s1)
    s0, s1 = _clip(-dy, ay - y0, s0, s1)
    return _clip(dy, y1 - ay, s0, s1)


@njit(cache=True)
def blocked(world, ax, ay, bx, by):
    """Is the line of sight from ``a`` to ``b`` cut by some obstacle (:func:`hides`)?

    Walks the grid cells the segment crosses (Amanatides and Woo 1987), testing the
    obstacles listed in each. Callers pass a pair's points in a fixed order (the lower
    index first), so that a link is seen or cut the same way from both ends."""
    if count(world) == 0:
        return False
    return sight_cut(world[CIRC], world[VERT], world[PPTR], world[BOX], world[GINFO],
                     world[GSTART], world[GITEMS], ax, ay, bx, by)


@njit(cache=True, inline="always")
def sight_cut(circ, vert, ptr, box, g, start, items, ax, ay, bx, by):
    """:func:`blocked` on the world's arrays, for loops over many pairs (each call with
    the world's tuple would count the references of its eleven arrays)."""
    x0, y0, cs, nx, ny = g[0], g[1], g[2], int(g[3]), int(g[4])
    fa = (ax - x0) / cs, (ay - y0) / cs
    fb = (bx - x0) / cs, (by - y0) / cs
    out = min(fa[0], fa[1], fb[0], fb[1]) < 0.0 or max(fa[0], fb[0]) >= nx \
        or max(fa[1], fb[1]) >= ny
    if not out:  # a short segment: the few cells of its box, no walk
        i0, i1 = int(min(fa[0], fb[0])), int(max(fa[0], fb[0]))
        j0, j1 = int(min(fa[1], fb[1])), int(max(fa[1], fb[1]))
        if (i1 - i0 + 1) * (j1 - j0 + 1) <= 4:
            for jj in range(j0, j1 + 1):
                for q in range(start[i0 + nx * jj], start[i1 + nx * jj + 1]):
                    if hides_on(circ, vert, ptr, box, items[q], ax, ay, bx, by):
                        return True
            return False
    s0, s1 = _clip_to_grid(g, ax, ay, bx, by) if out else (0.0, 1.0)
    if s0 > s1:
        return False
    dx, dy = bx - ax, by - ay
    i = min(max(int(math.floor(fa[0] + s0 * (fb[0] - fa[0]))), 0), nx - 1)
    j = min(max(int(math.floor(fa[1] + s0 * (fb[1] - fa[1]))), 0), ny - 1)
    ie = min(max(int(math.floor(fa[0] + s1 * (fb[0] - fa[0]))), 0), nx - 1)
    je = min(max(int(math.floor(fa[1] + s1 * (fb[1] - fa[1]))), 0), ny - 1)
    si = 1 if dx > 0 else -1
    sj = 1 if dy > 0 else -1
    tmx = ((i + (si > 0)) * cs + x0 - ax) / dx if dx != 0.0 else np.inf
    tmy = ((j + (sj > 0)) * cs + y0 - ay) / dy if dy != 0.0 else np.inf
    tdx = cs / abs(dx) if dx != 0.0 else np.inf
    tdy = cs / abs(dy) if dy != 0.0 else np.inf
    for _ in range(nx + ny + 2):
        c = i + nx * j
        for q in range(start[c], start[c + 1]):
            if hides_on(circ, vert, ptr, box, items[q], ax, ay, bx, by):
                return True
        if i == ie and j == je:
            break
        if tmx < tmy:
            i += si
            tmx += tdx
        else:
            j += sj
            tmy += tdy
        if i < 0 or j < 0 or i >= nx or j >= ny:
            break
    return False


@njit(cache=True)
def clear_around(world, x, r, out):
    """``out[k]``: no obstacle within ``r`` of point ``x[k]`` (every cell of the grid
    that the square ``x[k] +- r`` meets lists none), so that no line of sight shorter
    than ``r`` from it can be cut."""
    g, start = world[GINFO], world[GSTART]
    x0, y0, cs, nx, ny = g[0], g[1], g[2], int(g[3]), int(g[4])
    for k in range(x.shape[0]):
        i0 = max(int(math.floor((x[k, 0] - r - x0) / cs)), 0)
        i1 = min(int(math.floor((x[k, 0] + r - x0) / cs)), nx - 1)
        j0 = max(int(math.floor((x[k, 1] - r - y0) / cs)), 0)
        j1 = min(int(math.floor((x[k, 1] + r - y0) / cs)), ny - 1)
        clear = True
        for j in range(j0, j1 + 1):
            if i0 <= i1 and start[i1 + nx * j + 1] > start[i0 + nx * j]:
                clear = False
        out[k] = clear or count(world) == 0


@njit(cache=True, inline="always")
def _bearing(dx, dy):
    # a pseudo-angle of (dx, dy) in [0, 4): increasing with the angle, as atan2 but for
    # a division (the "diamond angle"); bins of it stand for angular sectors
    t = dy / (abs(dx) + abs(dy)) if dx != 0.0 or dy != 0.0 else 0.0
    return 2.0 - t if dx < 0.0 else (4.0 + t if t < 0.0 else t)


@njit(cache=True)
def shadows(world, px, py):
    """The obstacles that may hide something from the viewpoint ``p``, by bearing: CSR
    ``(ptr, items)`` over :data:`SHADOW_BINS` bins of the bearing (a pseudo-angle,
    :func:`_bearing`; :func:`bearing_bin`), each listing the obstacles whose holding disc
    (``BOUND``) spans some of it, and ``near2[o]``, the squared distance from ``p`` to
    that disc. A point ``a`` is hidden from ``p`` when one of its bin's obstacles nearer
    than it hides the segment (:func:`hides`, of the segment from ``a`` to ``p`` as
    :func:`blocked` takes it): the same answer as :func:`blocked`, a few tests a point
    instead of a walk."""
    bound = world[BOUND]
    O, nb = bound.shape[0], SHADOW_BINS
    w = 4.0 / nb
    lo, hi = np.empty(O, dtype=np.int64), np.empty(O, dtype=np.int64)
    near2 = np.empty(O)
    cnt = np.zeros(nb + 1, dtype=np.int64)
    for o in range(O):
        dx, dy = bound[o, 0] - px, bound[o, 1] - py
        d = math.sqrt(dx * dx + dy * dy)
        R = bound[o, 2] * (1.0 + 1e-9) + 1e-12
        near = max(d - R, 0.0)
        near2[o] = near * near
        if d <= R * 1.000001:
            lo[o], hi[o] = 0, nb - 1
        else:
            phi, half = math.atan2(dy, dx), math.asin(R / d) + 1e-9
            if half >= PI / 2:
                lo[o], hi[o] = 0, nb - 1
            else:
                a0 = _bearing(math.cos(phi - half), math.sin(phi - half))
                a1 = _bearing(math.cos(phi + half), math.sin(phi + half))
                lo[o] = int(math.floor(a0 / w))
                hi[o] = int(math.floor(a1 / w))
                if hi[o] < lo[o]:  # the sector wraps past bearing 0
                    hi[o] += nb
        for j in range(lo[o], hi[o] + 1):
            cnt[j % nb + 1] += 1
    for j in range(nb):
        cnt[j + 1] += cnt[j]
    fill = cnt[:-1].copy()
    items = np.empty(cnt[nb], dtype=np.int64)
    for o in range(O):
        for j in range(lo[o], hi[o] + 1):
            items[fill[j % nb]] = o
            fill[j % nb] += 1
    return cnt, items, near2


@njit(cache=True)
def bearing_bin(dx, dy, nb):
    """The bin of :func:`shadows` (of ``nb``) holding the bearing of ``(dx, dy)``."""
    return min(int(math.floor(_bearing(dx, dy) * (nb / 4.0))), nb - 1)


@njit(cache=True)
def give_way(side, xk, yk, xl, yl, side_l, reach):
    """The side a vehicle at ``k`` goes round an obstacle on (:func:`avoid`), given
    another at ``l`` within ``reach`` that goes round the other way (``side_l =
    -side``): it gives way and takes ``l``'s side, so that the two go round the same
    way. Met head on along a face, each would otherwise be held by the other's brake
    (docs/model.md §2, §7) for good. The caller lets the lower index keep its side.
    Returns the side."""
    if side == 0.0 or side_l != -side:
        return side
    dx, dy = xl - xk, yl - yk
    return side_l if dx * dx + dy * dy <= reach * reach else side


@njit(cache=True)
def avoid(world, px, py, vx, vy, side, r_avoid, k_avoid, v_max):
    """The desired velocity ``v`` of a vehicle at ``p`` steered around the obstacles
    within ``r_avoid`` (docs/model.md §7): a tangent rule, and boundary following with a
    remembered side round the nearest obstacle, as the bug algorithms do (Lumelsky and
    Stepanov 1987).

    Each obstacle near is taken as its convex hull (:func:`hull_surface`), at distance
    ``d`` with outward normal ``n``, ``s = 1 - d / r_avoid``, and ``v = v_n n + l t``
    with ``t`` its tangent to the vehicle's ``side`` (+1 counter-clockwise, -1
    clockwise). A velocity into the nearest one (``v_n < 0``) becomes
    ``(1 - s) v_n n + (s ||v|| + (1 - s) max(l, 0)) t``: at the surface the vehicle
    follows it at its commanded speed, and a lean against its side is dropped. A
    velocity into any other has the share ``s`` of its inward part turned along the
    surface, to the side it leans to. Each adds ``k_avoid s n``; ``||v|| <= v_max``;
    far off, ``v`` is unchanged. The side is chosen when a velocity first points into
    the nearest obstacle (the side ``v`` leans to, counter-clockwise when none) and kept
    while any obstacle is near. So a vehicle whose goal lies behind an obstacle goes
    round it, neither to and fro at the foot of a face nor to a stop where the lean and
    the turn balance: a continuous field round an obstacle has such a point; the
    remembered side is what removes it.

    Returns
    -------
    vx, vy : float
        The velocity.
    side : float
        The side to remember (0 when no obstacle is near).
    """
    if count(world) == 0:
        return vx, vy, 0.0
    c = _cell(world, px, py)
    if c < 0:
        return vx, vy, 0.0
    start, items = world[GSTART], world[GITEMS]
    nearest, dmin = -1, r_avoid
    for q in range(start[c], start[c + 1]):
        d, _, _ = hull_surface(world, items[q], px, py)
        if d < dmin:
            nearest, dmin = items[q], d
    if nearest < 0:
        return vx, vy, 0.0
    for q in range(start[c], start[c + 1]):
        o = items[q]
        d, nx, ny = hull_surface(world, o, px, py)
        if d >= r_avoid:
            continue
        s = 1.0 - max(d, 0.0) / r_avoid
        vn = vx * nx + vy * ny
        if vn < 0.0 and o == nearest:
            if side == 0.0:
                side = -1.0 if vx * (-ny) + vy * nx < 0.0 else 1.0
            tx, ty = side * (-ny), side * nx
            along = s * math.sqrt(vx * vx + vy * vy) + (1.0 - s) * max(vx * tx + vy * ty, 0.0)
            vx = (1.0 - s) * vn * nx + along * tx
            vy = (1.0 - s) * vn * ny + along * ty
        elif vn < 0.0:
            ux, uy = unit(vx - vn * nx, vy - vn * ny)
            if ux == 0.0 and uy == 0.0:
                ux, uy = -ny, nx
            vx += s * (-vn) * (nx + ux)
            vy += s * (-vn) * (ny + uy)
        vx += k_avoid * s * nx
        vy += k_avoid * s * ny
    vx, vy = clip(vx, vy, v_max)
    return vx, vy, side


@njit(cache=True)
def _first_hit(world, ax, ay, bx, by):
    # where the move ab first enters an obstacle: (s in [0, 1] or inf, normal there).
    # A move is shorter than the grid's reach (baitball.world.arrays): a's cell lists
    # every obstacle it can meet
    best, bnx, bny = np.inf, 0.0, 0.0
    c = _cell(world, ax, ay)
    if c < 0:
        return best, bnx, bny
    start, items = world[GSTART], world[GITEMS]
    circ, vert, ptr = world[CIRC], world[VERT], world[PPTR]
    C = circ.shape[0]
    dx, dy = bx - ax, by - ay
    for q in range(start[c], start[c + 1]):
        o = items[q]
        if o < C:
            cx, cy, r = circ[o, 0], circ[o, 1], circ[o, 2]
            fx, fy = ax - cx, ay - cy
            A = dx * dx + dy * dy
            Bh = fx * dx + fy * dy
            disc = Bh * Bh - A * (fx * fx + fy * fy - r * r)
            if A > 0 and disc >= 0.0:
                s = (-Bh - math.sqrt(disc)) / A
                if 0.0 <= s <= 1.0 and s < best:
                    best = s
                    bnx, bny = unit(ax + s * dx - cx, ay + s * dy - cy)
        else:
            a, b = ptr[o - C], ptr[o - C + 1]
            for i in range(a, b):
                j = i + 1 if i + 1 < b else a
                ex, ey = vert[j, 0] - vert[i, 0], vert[j, 1] - vert[i, 1]
                den = dx * ey - dy * ex  # the move along the edge's outward normal
                if den >= 0.0:  # parallel, or leaving: only entering counts
                    continue
                wx, wy = vert[i, 0] - ax, vert[i, 1] - ay
                s = (wx * ey - wy * ex) / den
                u = (wx * dy - wy * dx) / den
                if 0.0 <= s <= 1.0 and 0.0 <= u <= 1.0 and s < best:
                    best = s
                    bnx, bny = unit(ey, -ex)
    return best, bnx, bny


@njit(cache=True)
def slide(world, ax, ay, bx, by, skin):
    """The end of a move from ``a`` (outside every obstacle) towards ``b`` that never
    enters one (docs/model.md §7): where the move meets a surface it stops ``skin`` off
    it and the rest of the move goes on along the surface (its tangential part), up to
    MAX_SLIDES times; an end closer than ``skin / 4`` to a surface (a concave corner) is
    refused and the vehicle stays at ``a``. Returns the end point."""
    if count(world) == 0:
        return bx, by
    x0, y0 = ax, ay
    for _ in range(MAX_SLIDES):
        s, nx, ny = _first_hit(world, ax, ay, bx, by)
        if s == np.inf:
            break
        hx, hy = ax + s * (bx - ax) + skin * nx, ay + s * (by - ay) + skin * ny
        rx, ry = (bx - ax) * (1.0 - s), (by - ay) * (1.0 - s)
        rn = rx * nx + ry * ny
        ax, ay = hx, hy
        bx, by = hx + rx - rn * nx, hy + ry - rn * ny
    d, _, _, _ = clearance(world, bx, by)
    if d < 0.25 * skin:
        return x0, y0
    return bx, by


@njit(cache=True)
def push_out(world, px, py, skin):
    """``p`` moved, if it lies inside or within ``skin`` of an obstacle, to ``skin`` off
    it: along the nearest surface's normal, a few rounds (for corners); if that is not
    enough (below a narrow notch, inside overlapping obstacles), to the nearest of the
    points ``skin`` off the surface of each obstacle near (each disc's, each polygon
    edge's nearest point) that lies outside them all. A start position its jitter put
    into an obstacle."""
    x0, y0 = px, py
    for _ in range(2 * MAX_SLIDES):
        d, nx, ny, o = clearance(world, px, py)
        if o < 0 or d >= skin:
            return px, py
        px, py = px + (skin - d) * nx, py + (skin - d) * ny
    keep = skin * (1.0 - 1e-6)
    if clearance(world, px, py)[0] >= keep:
        return px, py
    c = _cell(world, x0, y0)
    start, items = world[GSTART], world[GITEMS]
    circ, vert, ptr = world[CIRC], world[VERT], world[PPTR]
    C = circ.shape[0]
    best, bx, by = np.inf, x0, y0
    for q in range(start[c], start[c + 1]):
        o = items[q]
        if o < C:
            ux, uy = unit(x0 - circ[o, 0], y0 - circ[o, 1])
            if ux == 0.0 and uy == 0.0:
                ux = 1.0
            cands = [(circ[o, 0] + (circ[o, 2] + skin) * ux,
                      circ[o, 1] + (circ[o, 2] + skin) * uy)]
        else:
            cands = [(0.0, 0.0)] * 0
            a, b = ptr[o - C], ptr[o - C + 1]
            for i in range(a, b):
                j = i + 1 if i + 1 < b else a
                ex, ey = vert[j, 0] - vert[i, 0], vert[j, 1] - vert[i, 1]
                L2 = ex * ex + ey * ey
                s = ((x0 - vert[i, 0]) * ex + (y0 - vert[i, 1]) * ey) / L2 if L2 > 0 else 0.0
                s = min(max(s, 0.0), 1.0)
                nx, ny = unit(ey, -ex)
                cands.append((vert[i, 0] + s * ex + skin * nx, vert[i, 1] + s * ey + skin * ny))
        for cx, cy in cands:
            e = math.hypot(cx - x0, cy - y0)
            if e < best and clearance(world, cx, cy)[0] >= keep:
                best, bx, by = e, cx, cy
    r = skin
    while best == np.inf and r < 1e3:  # none such (deep in a union): rings outwards
        for k in range(64):
            cx = x0 + r * math.cos(TWO_PI * k / 64)
            cy = y0 + r * math.sin(TWO_PI * k / 64)
            if clearance(world, cx, cy)[0] >= keep:
                best, bx, by = r, cx, cy
                break
        r *= 1.25
    return bx, by
