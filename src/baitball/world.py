"""The world's geometry: obstacles (listed and generated), their checks, and the arrays
the kernels take.

``world.obstacles`` lists discs and simple polygons; ``world.field`` generates a seeded
"unstructured" field of them (:func:`generate`). :func:`obstacles` gives both, in that
order: obstacle ``i`` of the lines and figures is ``obstacles(cfg)[i]``. :func:`check`
validates the geometry (a start position outside the arena; with shapely, a polygon that
crosses itself or has no area, an obstacle outside the arena, over a start position or
the food, or across the food's path), raising :class:`~baitball.errors.ConfigError`
with one line naming the start or the obstacle;
:func:`baitball.config.validate` calls it, so every configuration a command builds is
checked. :func:`arrays` lays the obstacles out for :mod:`baitball.models.obstacles`.

The field is part of the scenario, drawn from its own seed (``world.field.seed``): the
same for every episode, so that seeds vary the start and the noise, not the world.
"""

from __future__ import annotations

import functools
import math

import numpy as np
import shapely
from shapely.geometry import LineString, Point, Polygon, box
from shapely.geometry.polygon import orient
from shapely.validation import explain_validity

from .errors import ConfigError
from .parameters import CircleObstacle, Config, PolygonObstacle
from .geometry import grid_corner, grid_positions
from .models.obstacles import reach as _reach

#: Vertices of a generated polygon (least, most)
FIELD_VERTICES = (5, 9)
#: Tries to place each generated obstacle before the generator gives up
FIELD_TRIES = 200
#: The placement budget of a field: at most this many tries in all, and the generator
#: gives up after FIELD_STALL tries in a row that placed nothing (a field that cannot
#: be placed is refused in seconds, not after count x FIELD_TRIES tries)
FIELD_BUDGET = 50_000
FIELD_STALL = 2_000
#: Densest packing of equal discs in the plane (hexagonal): a field whose least discs
#: cannot fit at this density is refused before any try
_PACKING = math.pi / (2 * math.sqrt(3))
#: Start jitters (standard deviations) an obstacle must keep off a start position
JITTER_SIGMAS = 3.0
#: Segments of a circle drawn as a polygon (shapely's buffer, and the figures)
CIRCLE_SEGMENTS = 64


def shape(ob) -> Polygon:
    """The obstacle as a shapely polygon (a disc as a fine regular polygon)."""
    if isinstance(ob, CircleObstacle):
        return Point(ob.center).buffer(ob.radius, quad_segs=CIRCLE_SEGMENTS // 4)
    return Polygon(ob.points)


def gap(ob, other) -> float:
    """The least distance [m] between obstacle ``ob`` and ``other`` (another obstacle, or
    a shapely geometry), 0 when they meet: exact for discs, by their centre and radius
    (``shape`` draws them as polygons)."""
    if isinstance(other, (CircleObstacle, PolygonObstacle)):
        if isinstance(other, CircleObstacle):
            return max(gap(ob, Point(other.center)) - other.radius, 0.0)
        other = shape(other)
    if isinstance(ob, CircleObstacle):
        return max(Point(ob.center).distance(other) - ob.radius, 0.0)
    return shape(ob).distance(other)


def _gap_to_circle(ob, center, R) -> float:
    # the least distance between ob and the circle line of radius R about center, exact
    c = np.asarray(center, dtype=float)
    if isinstance(ob, CircleObstacle):
        return max(abs(np.hypot(*(np.asarray(ob.center) - c)) - R) - ob.radius, 0.0)
    near = shape(ob).distance(Point(c))           # 0 when the centre is inside
    far = np.hypot(*(np.asarray(ob.points) - c).T).max()
    return max(near - R, R - far, 0.0)


def start_positions(cfg: Config) -> list[tuple[str, np.ndarray]]:
    """The start grids before their jitter: ``[("prey", (N, 2)), ("predator", (P, 2))]``."""
    out = []
    for name, g in (("prey", cfg.prey), ("predator", cfg.predators)):
        out.append((name, grid_positions(g.count, g.start.center, g.start.spacing,
                                         g.start.cols)))
    return out


def food_path(cfg: Config):
    """The food's path as a shapely geometry (None when static or a random walk), and the
    waypoints polyline ``(W, 2)`` with its arc length at each point ``(W,)``."""
    m, x0 = cfg.food.motion, np.asarray(cfg.food.position, dtype=float)
    pts = np.zeros((0, 2))
    if m.kind == "linear":
        end = x0 + np.asarray(m.velocity) * cfg.sim.t_max
        geom = LineString([x0, end]) if not np.allclose(end, x0) else Point(x0)
    elif m.kind == "circle":
        geom = Point(m.center).buffer(m.radius, quad_segs=CIRCLE_SEGMENTS // 4).exterior
    elif m.kind == "waypoints":
        pts = np.vstack([x0[None], np.asarray(m.waypoints, dtype=float)]
                        + ([x0[None]] if m.loop else []))
        geom = LineString(pts) if len(pts) > 1 else Point(x0)
    else:
        geom = None
    s_at = np.concatenate([[0.0], np.cumsum(np.hypot(*np.diff(pts, axis=0).T))]) \
        if len(pts) else np.zeros(0)
    return geom, pts, s_at


def _keep_off(cfg: Config, ob, clearance: float = 0.0) -> str | None:
    """Why ``ob`` may not stand where it is, ``clearance`` off everything (None when it
    may): outside the arena, over a start position (within its jitter's reach), over the
    food or across its path. Touching counts as over."""
    A = cfg.sim.arena
    inside = max(abs(ob.center[0]), abs(ob.center[1])) + ob.radius <= A \
        if isinstance(ob, CircleObstacle) else shape(ob).within(box(-A, -A, A, A))
    if not inside:
        return f"lies outside the arena [-{A:g}, {A:g}]^2"
    for group, pts in start_positions(cfg):
        sd = cfg.prey.start.jitter if group == "prey" else cfg.predators.start.jitter
        keep = JITTER_SIGMAS * sd + cfg.world.skin + clearance
        d = np.hypot(*(pts - np.asarray(ob.center)).T) - ob.radius \
            if isinstance(ob, CircleObstacle) else \
            shapely.distance(shape(ob), shapely.points(pts))
        j = int(np.argmin(d))
        if d[j] < keep:
            x, y = pts[j]
            return (f"covers {group} start position {j} at ({x:g}, {y:g}) (an obstacle "
                    f"keeps {keep:g} m off it, {JITTER_SIGMAS:g} x its start jitter)")
    # a generated field leaves the survivors room at the food (within food_tol of it)
    room = clearance + cfg.sim.food_tol if clearance > 0 else 0.0
    g = gap(ob, Point(cfg.food.position))
    if g <= 0.0 or g < room:
        x, y = cfg.food.position
        return f"covers the food at ({x:g}, {y:g})"
    m = cfg.food.motion
    path, _, _ = food_path(cfg)
    if m.kind == "circle":
        g = _gap_to_circle(ob, m.center, m.radius)
    elif path is not None:
        g = gap(ob, path)
    if path is not None and (g <= 0.0 or g < clearance):
        return f"lies across the food's path ({m.kind})"
    return None


def _check_polygon(ob: PolygonObstacle) -> str | None:
    poly = Polygon(ob.points)
    pts = np.asarray(ob.points)
    if np.linalg.matrix_rank(pts - pts[0], tol=1e-9) < 2:
        return "is degenerate: its points lie on one line and enclose no area"
    if not poly.is_valid:
        why = explain_validity(poly)
        if "Self-intersection[" in why:
            x, y = why[why.index("[") + 1:-1].split()[:2]
            how = "touches" if why.lower().startswith("ring") else "crosses"
            why = f"it {how} itself at ({float(x):g}, {float(y):g})"
        return f"is not a simple polygon: {why[0].lower() + why[1:]}"
    if poly.area <= 1e-12:
        return "is degenerate: it encloses no area"
    return None


def _check_food(cfg: Config) -> None:
    # a moving food stays in the arena (a static one may lie anywhere, as it always could)
    m = cfg.food.motion
    if m.kind == "static":
        return
    A = cfg.sim.arena
    path, _, _ = food_path(cfg)
    geom = path if path is not None else Point(cfg.food.position)
    if not geom.within(box(-A, -A, A, A)):
        where, what = {
            "linear": ("food.motion.velocity", f"the food leaves the arena before t_max = "
                       f"{cfg.sim.t_max:g} s"),
            "circle": ("food.motion.radius", "the food's circle leaves the arena"),
            "waypoints": ("food.motion.waypoints", "the food's path leaves the arena"),
        }.get(m.kind, ("food.position", "a random-walk food starts outside the arena"))
        raise ConfigError(f"{where}: {what} [-{A:g}, {A:g}]^2")


def _check_starts(cfg: Config) -> None:
    # every start inside the arena, JITTER_SIGMAS of its jitter included: a prey that
    # started outside would count as escaped at the first step
    A = cfg.sim.arena
    for section, g in (("prey", cfg.prey), ("predators", cfg.predators)):
        keep = JITTER_SIGMAS * g.start.jitter
        x, y = grid_corner(g.count, g.start.center, g.start.spacing, g.start.cols)
        if max(abs(x), abs(y)) + keep >= A:
            raise ConfigError(f"{section}.start: a start position ({x:g}, {y:g}) is outside "
                              f"the arena [-{A:g}, {A:g}]^2 (or within {keep:g} m of its "
                              f"edge, {JITTER_SIGMAS:g} x the start jitter)")


def check(cfg: Config) -> None:
    """Validate the world's geometry (module docstring); raises ConfigError."""
    _check_starts(cfg)
    _check_food(cfg)
    for i, ob in enumerate(cfg.world.obstacles):
        why = _check_polygon(ob) if isinstance(ob, PolygonObstacle) else None
        why = why or _keep_off(cfg, ob)
        if why:
            raise ConfigError(f"world.obstacles[{i}] ({ob.kind}): {why}")
    obstacles(cfg)  # the field can be placed


@functools.lru_cache(maxsize=64)
def generate(cfg: Config) -> tuple:
    """The field of ``world.field`` (module docstring): ``count`` obstacles, discs and
    star-shaped polygons (``FIELD_VERTICES`` vertices at sorted random angles, each at a
    random radius within ``size``) in the share ``polygons``, placed uniformly at random
    at least ``margin`` inside the arena and ``clearance`` from one another, the start
    grids (beyond their jitter's reach), the food's path and the listed obstacles, and
    ``clearance + sim.food_tol`` from the food (room for the survivors there).
    Raises ConfigError when the field cannot be placed."""
    f = cfg.world.field
    if f.count == 0:
        return ()
    rng = np.random.default_rng(np.random.SeedSequence(f.seed))
    lo, hi = f.size
    A = cfg.sim.arena - f.margin - hi
    if A <= 0:
        raise ConfigError(f"world.field: an obstacle of radius {hi:g} m with margin "
                          f"{f.margin:g} m does not fit in the arena (half side "
                          f"{cfg.sim.arena:g} m)")
    # each obstacle holds a disc of radius lo and keeps clearance / 2 of room around it
    need = f.count * math.pi * (lo + f.clearance / 2) ** 2
    room = (2 * (A + hi + f.clearance / 2)) ** 2
    if need > _PACKING * room:
        raise ConfigError(f"world.field: {f.count} obstacles of radius at least {lo:g} m, "
                          f"{f.clearance:g} m apart, cannot fit in the arena (half side "
                          f"{cfg.sim.arena:g} m, margin {f.margin:g} m): lower count, size "
                          "or clearance, or widen sim.arena")
    listed = [(np.asarray(o.center, dtype=float), float(o.radius))
              if isinstance(o, CircleObstacle) else _bounding_circle(o)
              for o in cfg.world.obstacles]
    listed_c = np.array([c for c, _ in listed], dtype=float).reshape(-1, 2)
    listed_r = np.array([r for _, r in listed], dtype=float)
    listed_cores = np.empty(len(cfg.world.obstacles), dtype=object)
    listed_core_r = np.zeros(len(cfg.world.obstacles))
    for j, o in enumerate(cfg.world.obstacles):
        listed_cores[j], listed_core_r[j] = _core(o)
    placed: list = []
    centres, radii = np.zeros((f.count, 2)), np.zeros(f.count)
    cores, core_r = np.empty(f.count, dtype=object), np.zeros(f.count)
    tries = min(f.count * FIELD_TRIES, FIELD_BUDGET)
    stall = 0
    for tried in range(tries):
        if len(placed) == f.count or stall >= FIELD_STALL:
            break
        stall += 1
        c = rng.uniform(-A, A, size=2)
        if rng.uniform() < f.polygons:
            n = int(rng.integers(FIELD_VERTICES[0], FIELD_VERTICES[1] + 1))
            ang = np.sort(rng.uniform(0.0, 2 * math.pi, size=n))
            r = rng.uniform(lo, hi, size=n)
            pts = c + np.stack([r * np.cos(ang), r * np.sin(ang)], axis=1)
            ob = PolygonObstacle(points=tuple(map(tuple, pts.tolist())))
            if _check_polygon(ob):
                continue
            R = float(r.max())
        else:
            R = float(rng.uniform(lo, hi))
            ob = CircleObstacle(center=tuple(c.tolist()), radius=R)
        k = len(placed)
        near = np.flatnonzero(np.hypot(*(centres[:k] - c).T) < radii[:k] + R + f.clearance)
        core = _core(ob)
        if near.size and (_gaps(core, cores[near], core_r[near]) < f.clearance).any():
            continue
        close = np.flatnonzero(np.hypot(*(listed_c - c).T) < listed_r + R + f.clearance)
        if close.size and (_gaps(core, listed_cores[close], listed_core_r[close])
                           < f.clearance).any():
            continue
        if _keep_off(cfg, ob, f.clearance):
            continue
        placed.append(ob)
        centres[k], radii[k] = c, R
        cores[k], core_r[k] = core
        stall = 0
    if len(placed) < f.count:
        raise ConfigError(f"world.field: placed only {len(placed)} of {f.count} obstacles "
                          f"with clearance {f.clearance:g} m in {tried + 1:,} tries (the "
                          f"budget: {FIELD_BUDGET:,} in all, {FIELD_STALL:,} in a row "
                          "without one placed): lower count, size or clearance, or widen "
                          "sim.arena")
    return tuple(placed)


def _core(ob) -> tuple:
    """(geometry, radius) of an obstacle for :func:`_gaps`: a disc's centre point and
    radius, a polygon's shape and 0."""
    if isinstance(ob, CircleObstacle):
        return Point(ob.center), float(ob.radius)
    return shape(ob), 0.0


def _gaps(core: tuple, geoms: np.ndarray, radii: np.ndarray) -> np.ndarray:
    """:func:`gap` of one obstacle (its :func:`_core`) to many, in one shapely call:
    the same numbers, ``max(max(d - r, 0) - r_j, 0)`` with ``d`` between the cores."""
    geom, r = core
    d = shapely.distance(geom, geoms)
    return np.maximum(np.maximum(d - r, 0.0) - radii, 0.0)


def _bounding_circle(ob: PolygonObstacle) -> tuple[np.ndarray, float]:
    pts = np.asarray(ob.points, dtype=float)
    c = 0.5 * (pts.min(axis=0) + pts.max(axis=0))
    return c, float(np.hypot(*(pts - c).T).max())


def obstacles(cfg: Config) -> tuple:
    """Every obstacle of the world: the listed ones, then the generated field."""
    return tuple(cfg.world.obstacles) + generate(cfg)


def occluding(cfg: Config) -> bool:
    """Do obstacles block sight and links (``world.occlusion``, by default when any)?"""
    occ = cfg.world.occlusion
    return bool(obstacles(cfg)) if occ is None else bool(occ) and bool(obstacles(cfg))


@functools.lru_cache(maxsize=64)
def arrays(cfg: Config) -> tuple:
    """The world as the kernels take it (:mod:`baitball.models.obstacles`): discs, the
    polygons (counter-clockwise), the boxes, the obstacle grid, the food's path."""
    obs = obstacles(cfg)
    discs = [o for o in obs if isinstance(o, CircleObstacle)]
    polys = [o for o in obs if isinstance(o, PolygonObstacle)]
    circ = np.array([[*o.center, o.radius] for o in discs], dtype=float).reshape(-1, 3)
    rings = [np.asarray(orient(Polygon(o.points), 1.0).exterior.coords)[:-1] for o in polys]
    hulls = [np.asarray(orient(Polygon(o.points).convex_hull, 1.0).exterior.coords)[:-1]
             for o in polys]
    vert, pptr = _ragged(rings)
    hull, hptr = _ragged(hulls)
    boxes = np.array([[o.center[0] - o.radius, o.center[1] - o.radius,
                       o.center[0] + o.radius, o.center[1] + o.radius] for o in discs]
                     + [[*r.min(axis=0), *r.max(axis=0)] for r in rings],
                     dtype=float).reshape(-1, 4)
    R = _reach(cfg.world.r_avoid, cfg.sim.dt, max(cfg.prey.v_max, cfg.predators.v_max),
               cfg.world.skin)
    ginfo, start, items = _grid(boxes, R)
    _, path, s_at = food_path(cfg)
    bound = np.array([[*o.center, o.radius] for o in discs]
                     + [[*c, np.hypot(*(r - c).T).max()] for r in rings
                        for c in [0.5 * (r.min(axis=0) + r.max(axis=0))]],
                     dtype=float).reshape(-1, 3)
    out = (circ, vert, pptr, boxes, ginfo, start, items, path.reshape(-1, 2).astype(float),
           s_at.astype(float), hull, hptr, bound)
    for a in out:
        a.setflags(write=False)
    return out


def _ragged(rings: list) -> tuple[np.ndarray, np.ndarray]:
    # rings of points as one array and the CSR pointer of each ring's first point
    pts = np.concatenate(rings) if rings else np.zeros((0, 2))
    return pts.astype(float), np.concatenate([[0], np.cumsum([len(r) for r in rings])]
                                              ).astype(np.int64)


def _grid(boxes: np.ndarray, reach: float):
    """The obstacle grid: cells of a side at least ``reach`` over the obstacles' boxes
    grown by ``reach``, about four cells an obstacle; each cell lists, ascending, the
    obstacles whose grown box meets it (CSR ``start, items``)."""
    O = len(boxes)
    if O == 0:
        return np.array([0.0, 0.0, 1.0, 1.0, 1.0]), np.zeros(2, dtype=np.int64), \
            np.zeros(0, dtype=np.int64)
    grown = boxes + np.array([-reach, -reach, reach, reach])
    x0, y0 = grown[:, 0].min(), grown[:, 1].min()
    w, h = grown[:, 2].max() - x0, grown[:, 3].max() - y0
    cs = max(reach, math.sqrt(w * h / (4.0 * O)))
    nx, ny = int(w // cs) + 1, int(h // cs) + 1
    cells: list[list[int]] = [[] for _ in range(nx * ny)]
    for o, (a, b, c, d) in enumerate(grown):
        for j in range(int((b - y0) // cs), min(int((d - y0) // cs), ny - 1) + 1):
            for i in range(int((a - x0) // cs), min(int((c - x0) // cs), nx - 1) + 1):
                cells[i + nx * j].append(o)
    start = np.concatenate([[0], np.cumsum([len(c) for c in cells])]).astype(np.int64)
    items = np.array([o for c in cells for o in c], dtype=np.int64)
    return np.array([x0, y0, cs, nx, ny], dtype=float), start, items
