"""The compiled obstacle geometry of ``models/obstacles.py`` against closed forms and a
shapely reference: signed distance and normal, the convex hull, clearance, sight through
the grid, the no-penetration slide, avoidance and the push out of a start position."""

from __future__ import annotations

import math

import numpy as np
import pytest
import shapely
from hypothesis import assume, given, settings
from hypothesis import strategies as st
from shapely.geometry import LineString, Point, Polygon
from shapely.geometry.polygon import orient

from baitball import world
from baitball.config import CircleObstacle
from baitball.models import obstacles as ob

from worlds import circle, field_config, polygon, signed_distance, world_of

SKIN = 1e-3
R_AVOID, K_AVOID, V_MAX = 1.0, 0.5, 2.0
SEEDS = [0, 1, 2, 3, 4, 5]

SQUARE = [(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)]
TRIANGLE = [(0.0, 0.0), (3.0, 0.0), (0.0, 2.0)]
L_SHAPE = [(0.0, 0.0), (2.0, 0.0), (2.0, 1.0), (1.0, 1.0), (1.0, 2.0), (0.0, 2.0)]
#: a U: its pocket x in (-1, 1), y in (1, 3) lies outside the polygon, inside its hull
U_SHAPE = [(-2.0, 0.0), (2.0, 0.0), (2.0, 3.0), (1.0, 3.0), (1.0, 1.0), (-1.0, 1.0),
           (-1.0, 3.0), (-2.0, 3.0)]
STAR = [(2.0 * math.cos(a), 2.0 * math.sin(a)) if k % 2 == 0
        else (0.7 * math.cos(a), 0.7 * math.sin(a))
        for k, a in enumerate(np.linspace(0.0, 2 * math.pi, 10, endpoint=False))]
POLYGONS = {"square": SQUARE, "triangle": TRIANGLE, "l-shape": L_SHAPE, "u-shape": U_SHAPE,
            "star": STAR}
NON_CONVEX = {k: POLYGONS[k] for k in ("l-shape", "u-shape", "star")}
ORDERS = {"counter-clockwise": lambda p: p, "clockwise": lambda p: p[::-1]}

#: coordinates on a 1e-12 grid: no offsets so small that their squares are subnormal
#: (test_circle_surface_normal_is_unit_however_close_to_the_centre covers those)
coord = st.floats(-4.0, 4.0, allow_nan=False).map(lambda v: round(v, 12))
quick = settings(max_examples=300, deadline=None)


def ordered(cfg):
    """The obstacles in the kernels' order: discs first, then polygons."""
    obs = world.obstacles(cfg)
    return [o for o in obs if isinstance(o, CircleObstacle)] + \
        [o for o in obs if not isinstance(o, CircleObstacle)]


def ring(points):
    """The polygon's vertices counter-clockwise, as ``polygon_surface`` takes them."""
    return np.asarray(orient(Polygon(points), 1.0).exterior.coords)[:-1].copy()


def on_boundary(boundary, x, y, tol=1e-9):
    return boundary.distance(Point(x, y)) < tol


# ----------------------------------------------------------------- reach, count


def test_reach_is_the_avoidance_reach_or_the_longest_move_plus_the_skin():
    assert ob.reach(1.0, 0.1, 1.3, 1e-3) == pytest.approx(1.001, abs=1e-15)
    assert ob.reach(0.1, 0.5, 6.0, 0.01) == pytest.approx(3.01, abs=1e-15)


def test_count_is_discs_plus_polygons():
    assert ob.count(world_of()) == 0
    assert ob.count(world_of(circle(0, 0, 1))) == 1
    assert ob.count(world_of(circle(0, 0, 1), polygon(*L_SHAPE), circle(3, 3, 0.5),
                             polygon(*TRIANGLE))) == 4


# --------------------------------------------------------------- circle_surface


def test_circle_surface_closed_form():
    assert ob.circle_surface(1.0, 2.0, 1.0, 4.0, 6.0) == pytest.approx((4.0, 0.6, 0.8))
    assert ob.circle_surface(0.0, 0.0, 2.0, 0.0, -0.5) == pytest.approx((-1.5, 0.0, -1.0))
    assert ob.circle_surface(0.0, 0.0, 2.0, 0.0, 2.0) == pytest.approx((0.0, 0.0, 1.0))


def test_circle_surface_at_the_centre_is_minus_the_radius_along_x():
    assert ob.circle_surface(3.0, -1.0, 0.7, 3.0, -1.0) == (-0.7, 1.0, 0.0)


@pytest.mark.parametrize("offset", [1e-150, 1e-158, 1e-160, 1e-161, 3e-162, 1e-200])
def test_circle_surface_normal_is_unit_however_close_to_the_centre(offset):
    """A point ``offset`` above the centre (its square subnormal or zero below about
    1e-154): the distance is -r and the normal has norm 1."""
    d, nx, ny = ob.circle_surface(0.0, 0.0, 1.0, 0.0, offset)
    assert d == pytest.approx(-1.0, abs=1e-12)
    assert math.hypot(nx, ny) == pytest.approx(1.0, abs=1e-12), (nx, ny)


@quick
@given(cx=coord, cy=coord, r=st.floats(0.1, 3.0), px=coord, py=coord)
def test_circle_surface_matches_shapely(cx, cy, r, px, py):
    d, nx, ny = ob.circle_surface(cx, cy, r, px, py)
    want = Point(cx, cy).distance(Point(px, py)) - r
    assert d == pytest.approx(want, abs=1e-9)
    assert math.hypot(nx, ny) == pytest.approx(1.0, abs=1e-12)
    # the nearest surface point is p - d n, at distance r from the centre
    assert math.hypot(px - d * nx - cx, py - d * ny - cy) == pytest.approx(r, abs=1e-9)


# -------------------------------------------------------------- polygon_surface


def test_polygon_surface_square_closed_form():
    v = ring(SQUARE)
    s2 = math.sqrt(0.5)
    cases = {(0.0, -3.0): (2.0, 0.0, -1.0),          # below: to the bottom edge
             (3.0, 0.5): (2.0, 1.0, 0.0),            # right
             (2.0, 2.0): (math.sqrt(2), s2, s2),     # off a corner: along the diagonal
             (0.0, 0.75): (-0.25, 0.0, 1.0),         # inside near the top: out through it
             (-0.9, 0.0): (-0.1, -1.0, 0.0)}         # inside near the left
    for (px, py), want in cases.items():
        assert ob.polygon_surface(v, 0, 4, px, py) == pytest.approx(want, abs=1e-12), (px, py)


def test_polygon_surface_on_an_edge_is_zero_with_the_edge_normal():
    v = ring(SQUARE)
    assert ob.polygon_surface(v, 0, 4, 0.0, -1.0) == pytest.approx((0.0, 0.0, -1.0))
    assert ob.polygon_surface(v, 0, 4, 1.0, 0.25) == pytest.approx((0.0, 1.0, 0.0))
    assert ob.polygon_surface(v, 0, 4, 0.5, 1.0) == pytest.approx((0.0, 0.0, 1.0))
    assert ob.polygon_surface(v, 0, 4, -1.0, -0.5) == pytest.approx((0.0, -1.0, 0.0))


def test_polygon_surface_reads_only_its_slice():
    # two polygons in one vertex array: the second's answer ignores the first's vertices
    v = np.vstack([ring(SQUARE), ring(TRIANGLE) + 10.0])
    assert ob.polygon_surface(v, 4, 7, 10.0 + 1.0, 10.0 - 2.0) == pytest.approx(
        (2.0, 0.0, -1.0))
    assert ob.polygon_surface(v, 0, 4, 0.0, -3.0) == pytest.approx((2.0, 0.0, -1.0))


def test_polygon_surface_in_a_pocket_is_outside():
    v = ring(U_SHAPE)
    d, nx, ny = ob.polygon_surface(v, 0, len(v), 0.0, 1.5)
    assert (d, nx, ny) == pytest.approx((0.5, 0.0, 1.0))   # up from the pocket's floor


@pytest.mark.parametrize("order", ORDERS, ids=list(ORDERS))
@pytest.mark.parametrize("name", POLYGONS, ids=list(POLYGONS))
@quick
@given(px=coord, py=coord)
def test_polygon_surface_matches_shapely(name, order, px, py):
    """Through world.arrays, either vertex order of the config: shapely's distance to the
    boundary, negative inside, and p - d n on the boundary."""
    pts = ORDERS[order](POLYGONS[name])
    W = world_of(polygon(*pts))
    d, nx, ny = ob.polygon_surface(W[ob.VERT], W[ob.PPTR][0], W[ob.PPTR][1], px, py)
    poly = Polygon(pts)
    dist = poly.exterior.distance(Point(px, py))
    want = -dist if poly.contains(Point(px, py)) else dist
    assert d == pytest.approx(want, abs=1e-9)
    assert math.hypot(nx, ny) == pytest.approx(1.0, abs=1e-12)
    assert on_boundary(poly.exterior, px - d * nx, py - d * ny)


@pytest.mark.parametrize("name", POLYGONS, ids=list(POLYGONS))
def test_world_arrays_give_both_orders_the_same_counter_clockwise_ring(name):
    a = world_of(polygon(*POLYGONS[name]))[ob.VERT]
    b = world_of(polygon(*POLYGONS[name][::-1]))[ob.VERT]
    assert Polygon(a).exterior.is_ccw and Polygon(b).exterior.is_ccw
    assert {tuple(p) for p in a} == {tuple(p) for p in b} == set(POLYGONS[name])


@pytest.mark.parametrize("name", POLYGONS, ids=list(POLYGONS))
def test_polygon_surface_normal_on_the_boundary_points_out(name):
    """On every edge's midpoint: distance 0, the edge's outward normal (a small step
    along it leaves the polygon)."""
    W = world_of(polygon(*POLYGONS[name][::-1]))
    v = W[ob.VERT]
    poly = Polygon(POLYGONS[name])
    for i in range(len(v)):
        mx, my = (v[i] + v[(i + 1) % len(v)]) / 2
        d, nx, ny = ob.polygon_surface(v, 0, len(v), mx, my)
        assert d == pytest.approx(0.0, abs=1e-12)
        assert not poly.contains(Point(mx + 1e-6 * nx, my + 1e-6 * ny)), i
        assert poly.contains(Point(mx - 1e-6 * nx, my - 1e-6 * ny)), i


def edge_point(ring_, k, f):
    """The point a fraction ``f`` along edge ``k`` of the counter-clockwise ring, and
    that edge's outward unit normal."""
    a, b = ring_[k % len(ring_)], ring_[(k + 1) % len(ring_)]
    e = b - a
    return a + f * e, np.array([e[1], -e[0]]) / math.hypot(*e)


@pytest.mark.parametrize("name", POLYGONS, ids=list(POLYGONS))
@quick
@given(k=st.integers(0, 9), f=st.floats(0.01, 0.99))
def test_polygon_surface_on_an_edge_has_that_edges_normal(name, k, f):
    """A point on an edge, away from its ends (rounded: within about 1e-16 of it): the
    distance is 0 and the normal is the edge's outward normal, not the direction of the
    rounding error."""
    v = ring(POLYGONS[name])
    (px, py), n = edge_point(v, k, f)
    d, nx, ny = ob.polygon_surface(v, 0, len(v), px, py)
    assert d == pytest.approx(0.0, abs=1e-12)
    assert (nx, ny) == pytest.approx(tuple(n), abs=1e-9), (px, py)


# ------------------------------------------------------------ surface, hull_surface


@quick
@given(px=coord, py=coord)
def test_surface_dispatches_discs_then_polygons(px, py):
    W = world_of(polygon(*L_SHAPE), circle(-2.5, 2.5, 0.8))   # the disc is obstacle 0
    assert ob.surface(W, 0, px, py) == ob.circle_surface(-2.5, 2.5, 0.8, px, py)
    assert ob.surface(W, 1, px, py) == ob.polygon_surface(W[ob.VERT], 0, 6, px, py)
    assert ob.surface(W, 0, px, py)[0] == pytest.approx(
        Point(-2.5, 2.5).distance(Point(px, py)) - 0.8, abs=1e-9)


@pytest.mark.parametrize("name", POLYGONS, ids=list(POLYGONS))
@quick
@given(px=coord, py=coord)
def test_hull_surface_is_the_distance_to_the_convex_hull(name, px, py):
    W = world_of(polygon(*POLYGONS[name]), circle(-3.0, 3.0, 0.5))
    hull = Polygon(POLYGONS[name]).convex_hull
    d, nx, ny = ob.hull_surface(W, 1, px, py)
    dist = hull.exterior.distance(Point(px, py))
    assert d == pytest.approx(-dist if hull.contains(Point(px, py)) else dist, abs=1e-9)
    assert on_boundary(hull.exterior, px - d * nx, py - d * ny)
    assert ob.hull_surface(W, 0, px, py) == ob.circle_surface(-3.0, 3.0, 0.5, px, py)


def test_hull_of_a_convex_polygon_is_the_polygon():
    W = world_of(polygon(*SQUARE))
    for p in [(0.0, 0.0), (3.0, 0.5), (2.0, 2.0), (0.0, 0.75)]:
        assert ob.hull_surface(W, 0, *p) == pytest.approx(ob.surface(W, 0, *p), abs=1e-12)


def test_hull_closes_the_pocket():
    W = world_of(polygon(*U_SHAPE))
    assert ob.surface(W, 0, 0.0, 2.5)[0] == pytest.approx(1.0)        # in the pocket: outside
    assert ob.hull_surface(W, 0, 0.0, 2.5) == pytest.approx((-0.5, 0.0, 1.0))  # hull: inside


# -------------------------------------------------------------------- clearance


def test_clearance_without_obstacles_is_inf():
    assert ob.clearance(world_of(), 0.0, 0.0) == (math.inf, 0.0, 0.0, -1)


def test_clearance_outside_the_grid_is_inf():
    W = world_of(circle(0.0, 0.0, 1.0))
    assert ob.clearance(W, 9.0, 9.0) == (math.inf, 0.0, 0.0, -1)


@pytest.mark.parametrize("seed", SEEDS[:3])
def test_clearance_is_the_nearest_obstacle_within_reach(seed):
    cfg = field_config(seed)
    W, obs = world.arrays(cfg), ordered(cfg)
    R = ob.reach(cfg.world.r_avoid, cfg.sim.dt, max(cfg.prey.v_max, cfg.predators.v_max),
                 cfg.world.skin)
    rng = np.random.default_rng(seed)
    for px, py in rng.uniform(-11.0, 11.0, size=(1500, 2)):
        ds = [signed_distance(o, px, py) for o in obs]
        d, nx, ny, o = ob.clearance(W, px, py)
        if min(ds) < R:
            assert d == pytest.approx(min(ds), abs=1e-9), (px, py)
            assert ds[o] == pytest.approx(d, abs=1e-9)
            assert (nx, ny) == ob.surface(W, o, px, py)[1:]
        else:
            assert d >= min(ds) - 1e-9


# ---------------------------------------------------------------- hides, blocked


def sight_reference(obs, segs):
    """Per obstacle and segment: does it cut the segment (shapely)? A disc when the
    segment passes strictly closer than its radius to the centre, a polygon when the
    segment meets its boundary. Also, per segment, whether the reference is ambiguous
    (within 1e-9 of the rule's threshold) or an end is inside or on an obstacle."""
    lines = shapely.linestrings(segs)
    ends = shapely.points(segs.reshape(-1, 2))
    cut = np.zeros((len(obs), len(segs)), dtype=bool)
    skip = np.zeros(len(segs), dtype=bool)
    for k, o in enumerate(obs):
        if isinstance(o, CircleObstacle):
            d = shapely.distance(lines, Point(o.center))
            cut[k] = d < o.radius
            skip |= np.abs(d - o.radius) < 1e-9
            skip |= (shapely.distance(ends, Point(o.center)) <= o.radius + 1e-9
                     ).reshape(-1, 2).any(axis=1)
        else:
            poly = Polygon(o.points)
            cut[k] = shapely.intersects(lines, poly.exterior)
            skip |= ~cut[k] & (shapely.distance(lines, poly.exterior) < 1e-9)
            skip |= (shapely.distance(ends, poly.exterior) < 1e-9).reshape(-1, 2).any(axis=1)
            skip |= shapely.contains(poly, ends).reshape(-1, 2).any(axis=1)
    return cut, skip


def random_segments(rng, n):
    """Segments of every kind: short ones between vehicles, long ones across the arena,
    ones that leave the grid or lie wholly outside it, and axis-parallel ones."""
    a = rng.uniform(-10.0, 10.0, size=(n, 2))
    short = a + rng.normal(0.0, 1.5, size=(n, 2))
    wide = rng.uniform(-15.0, 15.0, size=(n, 2))
    across = np.stack([np.full(n, -14.0), rng.uniform(-12, 12, n)], axis=1)
    other = np.stack([np.full(n, 14.0), rng.uniform(-12, 12, n)], axis=1)
    vertical = np.stack([a[:, 0], rng.uniform(-15, 15, n)], axis=1)
    horizontal = np.stack([rng.uniform(-15, 15, n), a[:, 1]], axis=1)
    return np.concatenate([
        np.stack([a, short], axis=1),
        np.stack([a, wide], axis=1),
        np.stack([wide[::-1], wide], axis=1),
        np.stack([across, other[::-1]], axis=1),
        np.stack([a, vertical], axis=1),
        np.stack([a, horizontal], axis=1),
    ])


@pytest.mark.parametrize("seed", SEEDS)
def test_hides_matches_shapely_in_a_random_field(seed):
    cfg = field_config(seed)
    W, obs = world.arrays(cfg), ordered(cfg)
    segs = random_segments(np.random.default_rng(100 + seed), 150)
    cut, skip = sight_reference(obs, segs)
    for k in range(len(obs)):
        for q in np.flatnonzero(~skip):
            (ax, ay), (bx, by) = segs[q]
            assert ob.hides(W, k, ax, ay, bx, by) == cut[k, q], (k, segs[q].tolist())


@pytest.mark.parametrize("seed", SEEDS)
def test_blocked_matches_shapely_in_a_random_field(seed):
    cfg = field_config(seed)
    W, obs = world.arrays(cfg), ordered(cfg)
    segs = random_segments(np.random.default_rng(seed), 500)
    cut, skip = sight_reference(obs, segs)
    assert skip.mean() < 0.5 and cut.any(axis=0)[~skip].mean() > 0.2   # a real test
    for q in np.flatnonzero(~skip):
        (ax, ay), (bx, by) = segs[q]
        assert ob.blocked(W, ax, ay, bx, by) == cut[:, q].any(), segs[q].tolist()


def test_blocked_across_the_whole_grid_by_one_small_disc():
    """A long line of sight crossing every column of the grid, cut only by one small
    disc in its middle, and the same line just clear of it."""
    W = world_of(circle(-8.0, 3.0, 0.5), circle(8.0, -3.0, 0.5), circle(0.0, 0.0, 0.2))
    assert W[ob.GINFO][3] >= 3
    assert ob.blocked(W, -20.0, 0.1, 20.0, -0.1)
    assert ob.blocked(W, 20.0, -0.1, -20.0, 0.1)
    assert not ob.blocked(W, -20.0, 0.25, 20.0, 0.25)


def test_blocked_outside_the_grid_is_clear():
    W = world_of(circle(0.0, 0.0, 1.0))
    assert not ob.blocked(W, 5.0, -5.0, 5.0, 5.0)     # beside the grid
    assert not ob.blocked(W, -9.0, 9.0, 9.0, 9.0)     # above it
    assert ob.blocked(W, -9.0, 0.0, 9.0, 0.0)         # through it, ends outside


def test_blocked_without_obstacles_is_clear():
    assert not ob.blocked(world_of(), -9.0, 0.0, 9.0, 0.0)


def test_hides_disc_rule_is_strictly_closer_than_the_radius():
    W = world_of(circle(0.0, 0.0, 1.0))
    assert not ob.hides(W, 0, -3.0, 1.0, 3.0, 1.0)          # tangent: not cut
    assert ob.hides(W, 0, -3.0, 0.999, 3.0, 0.999)
    assert not ob.hides(W, 0, -3.0, 1.001, 3.0, 1.001)
    assert not ob.hides(W, 0, 2.0, 0.0, 3.0, 0.0)           # pointing at it, short of it


def test_hides_polygon_when_the_segment_meets_an_edge():
    W = world_of(polygon(*SQUARE))
    assert ob.hides(W, 0, -3.0, 0.0, 3.0, 0.0)
    assert ob.hides(W, 0, -3.0, 1.0, 3.0, 1.0)              # along an edge: meets it
    assert ob.hides(W, 0, 2.0, 0.0, 0.0, 2.0)               # through the corner (1, 1)
    assert not ob.hides(W, 0, 2.0, 0.1, 0.1, 2.0)
    assert not ob.hides(W, 0, -3.0, 1.001, 3.0, 1.001)


def test_hides_across_the_pocket_of_a_non_convex_polygon():
    W = world_of(polygon(*U_SHAPE))
    assert not ob.hides(W, 0, 0.0, 1.5, 0.0, 5.0)            # out of the pocket's mouth
    assert ob.hides(W, 0, -0.5, 2.0, 3.0, 2.0)               # through an arm


# ------------------------------------------------------------------------ slide


WALL = [(-3.0, -2.0), (3.0, -2.0), (3.0, 0.0), (-3.0, 0.0)]          # its top along y = 0
LONG_REACH = ["world.r_avoid=2"]                                     # moves up to 2 m


def test_slide_without_obstacles_is_the_move():
    assert ob.slide(world_of(), 0.0, 0.0, 0.3, -0.2, SKIN) == (0.3, -0.2)


def test_slide_in_free_space_is_the_move_bit_for_bit():
    W = world_of(circle(0.0, 0.0, 1.0), polygon(*[(x + 3, y) for x, y in L_SHAPE]))
    rng = np.random.default_rng(7)
    n = 0
    for ax, ay, dx, dy in np.column_stack([rng.uniform(-5, 6, (400, 2)),
                                           rng.normal(0, 0.3, (400, 2))]):
        bx, by = ax + dx, ay + dy
        line = LineString([(ax, ay), (bx, by)])
        if line.distance(Point(0, 0)) < 1.0 + SKIN or \
                line.distance(Polygon([(x + 3, y) for x, y in L_SHAPE])) < SKIN:
            continue
        n += 1
        assert ob.slide(W, ax, ay, bx, by, SKIN) == (bx, by)
    assert n > 200


def test_slide_along_a_wall_keeps_the_tangential_displacement():
    W = world_of(polygon(*WALL), overrides=LONG_REACH)
    x, y = ob.slide(W, 0.0, 0.5, 1.0, -0.5, SKIN)
    assert (x, y) == pytest.approx((1.0, SKIN), abs=1e-12)


def test_slide_head_on_into_a_wall_stops_a_skin_off_it():
    W = world_of(polygon(*WALL))
    assert ob.slide(W, 0.2, 0.5, 0.2, -0.3, SKIN) == pytest.approx((0.2, SKIN), abs=1e-12)


def test_slide_along_a_disc_stops_a_skin_off_it_and_keeps_the_tangential_part():
    # a move straight down onto the disc's top: the remainder is all normal, nothing left
    W = world_of(circle(0.0, 0.0, 1.0), overrides=LONG_REACH)
    assert ob.slide(W, 0.0, 1.5, 0.0, 0.5, SKIN) == pytest.approx((0.0, 1.0 + SKIN))
    # a move that meets the disc at (0, 1) obliquely: the tangential rest goes on along x
    x, y = ob.slide(W, -0.4, 1.4, 0.4, 0.6, SKIN)
    assert (x, y) == pytest.approx((0.4, 1.0 + SKIN), abs=1e-12)


def test_slide_into_a_concave_corner_stops_a_skin_off_both_walls():
    W = world_of(polygon((0, 0), (4, 0), (4, 1), (1, 1), (1, 4), (0, 4)), overrides=LONG_REACH)
    x, y = ob.slide(W, 1.5, 1.5, 0.7, 0.7, SKIN)
    assert (x, y) == pytest.approx((1.0 + SKIN, 1.0 + SKIN), abs=1e-12)


def slide_ends_outside(W, shapes, ax, ay, bx, by):
    x, y = ob.slide(W, ax, ay, bx, by, SKIN)
    for o in shapes:
        assert not o.contains(Point(x, y)), ((ax, ay), (bx, by), (x, y))
        assert o.exterior.distance(Point(x, y)) >= SKIN / 4 * (1 - 1e-9), \
            ((ax, ay), (bx, by), (x, y))
    return x, y


move = st.tuples(st.floats(0.0, 2 * math.pi), st.floats(0.0, 1.0))


@quick
@given(theta=st.floats(0.0, 2 * math.pi), gap=st.floats(SKIN / 4, 1.0), m=move)
def test_slide_never_enters_a_disc(theta, gap, m):
    W = world_of(circle(0.0, 0.0, 1.0))
    ax, ay = (1.0 + gap) * math.cos(theta), (1.0 + gap) * math.sin(theta)
    bx, by = ax + m[1] * math.cos(m[0]), ay + m[1] * math.sin(m[0])
    x, y = ob.slide(W, ax, ay, bx, by, SKIN)
    assert math.hypot(x, y) >= 1.0 + SKIN / 4 - 1e-12, ((ax, ay), (bx, by), (x, y))
    # one slide round a convex shape: the chord to the end never cuts it either
    assert LineString([(ax, ay), (x, y)]).distance(Point(0, 0)) >= 1.0 - 1e-12


@pytest.mark.parametrize("name", POLYGONS, ids=list(POLYGONS))
@quick
@given(ax=coord, ay=coord, m=move)
def test_slide_never_enters_a_polygon(name, ax, ay, m):
    W = world_of(polygon(*POLYGONS[name]))
    poly = Polygon(POLYGONS[name])
    assume(not poly.contains(Point(ax, ay)))
    assume(poly.exterior.distance(Point(ax, ay)) >= SKIN / 4)
    slide_ends_outside(W, [poly], ax, ay, ax + m[1] * math.cos(m[0]),
                       ay + m[1] * math.sin(m[0]))


@pytest.mark.slow
@pytest.mark.parametrize("seed", SEEDS[:3])
def test_slide_never_enters_an_obstacle_of_a_random_field(seed):
    cfg = field_config(seed)
    W, obs = world.arrays(cfg), ordered(cfg)
    rng = np.random.default_rng(seed)
    moved = 0
    for ax, ay in rng.uniform(-10, 10, size=(3000, 2)):
        if min(signed_distance(o, ax, ay) for o in obs) < SKIN / 4:
            continue
        ang, L = rng.uniform(0, 2 * math.pi), rng.uniform(0, 1.0)
        x, y = ob.slide(W, ax, ay, ax + L * math.cos(ang), ay + L * math.sin(ang), SKIN)
        d = min(signed_distance(o, x, y) for o in obs)
        assert d >= SKIN / 4 * (1 - 1e-9), ((ax, ay), ang, L, (x, y))
        moved += (x, y) != (ax, ay)
    assert moved > 1000


@pytest.mark.parametrize("angle", [0.0, 0.3, 1.1, -0.7])
@pytest.mark.parametrize("thickness", [0.01, 3 * SKIN])
def test_slide_never_tunnels_through_a_thin_wall(angle, thickness):
    """A wall 6 m long and a few skins thick, turned by ``angle``: moves up to 1 m from
    above it end above it, however they meet it."""
    c, s = math.cos(angle), math.sin(angle)

    def turn(x, y):
        return c * x - s * y, s * x + c * y

    pts = [turn(x, y) for x, y in [(-3, 0), (3, 0), (3, thickness), (-3, thickness)]]
    W = world_of(polygon(*pts))
    poly = Polygon(pts)
    rng = np.random.default_rng(int(1000 * thickness) + 17)
    for _ in range(2000):
        u, h = rng.uniform(-1.5, 1.5), rng.uniform(SKIN / 4, 0.3) + thickness
        ax, ay = turn(u, h)
        ang, L = rng.uniform(math.pi, 2 * math.pi), rng.uniform(0, 1.0)   # downwards
        bx, by = ax + L * math.cos(angle + ang), ay + L * math.sin(angle + ang)
        x, y = ob.slide(W, ax, ay, bx, by, SKIN)
        height = -s * x + c * y            # the end's height over the wall's bottom
        assert height >= thickness + SKIN / 4 * (1 - 1e-6), ((ax, ay), (bx, by), (x, y))
        assert not poly.contains(Point(x, y))


# ------------------------------------------------------------------------ avoid


def test_avoid_without_obstacles_is_the_velocity():
    assert ob.avoid(world_of(), 0.0, 0.0, 3.0, 4.0, 1.0, R_AVOID, K_AVOID, V_MAX) == \
        (3.0, 4.0, 0.0)


@pytest.mark.parametrize("seed", SEEDS[:3])
def test_avoid_far_from_obstacles_is_the_velocity_bit_for_bit(seed):
    """Beyond r_avoid of every obstacle's hull: v unchanged (not even clipped to v_max)
    and no side remembered."""
    cfg = field_config(seed)
    W = world.arrays(cfg)
    hulls = [Point(o.center).buffer(o.radius + R_AVOID + 1e-6, quad_segs=64)
             if isinstance(o, CircleObstacle)
             else Polygon(o.points).convex_hull.buffer(R_AVOID + 1e-6, quad_segs=64)
             for o in world.obstacles(cfg)]
    rng = np.random.default_rng(seed)
    n = 0
    for px, py, vx, vy in np.column_stack([rng.uniform(-12, 12, (2000, 2)),
                                           rng.normal(0, 2.0, (2000, 2))]):
        if any(h.contains(Point(px, py)) for h in hulls):
            continue
        n += 1
        assert ob.avoid(W, px, py, vx, vy, -1.0, R_AVOID, K_AVOID, V_MAX) == (vx, vy, 0.0)
    assert n > 300


def test_avoid_at_the_surface_follows_it_at_the_commanded_speed():
    """At (1, 0) on the unit disc, v = (-1, 0.3) into it, leaning counter-clockwise:
    v = ||v|| t + k_avoid n, t = (0, 1), n = (1, 0)."""
    W = world_of(circle(0.0, 0.0, 1.0))
    vx, vy, side = ob.avoid(W, 1.0, 0.0, -1.0, 0.3, 0.0, R_AVOID, K_AVOID, V_MAX)
    assert (vx, vy, side) == pytest.approx((K_AVOID, math.hypot(1.0, 0.3), 1.0), abs=1e-12)
    vx, vy, side = ob.avoid(W, 1.0, 0.0, -1.0, 0.3, 0.0, R_AVOID, 0.0, V_MAX)
    assert (vx, vy, side) == pytest.approx((0.0, math.hypot(1.0, 0.3), 1.0), abs=1e-12)


def test_avoid_at_the_surface_clips_to_v_max():
    W = world_of(circle(0.0, 0.0, 1.0))
    vx, vy, _ = ob.avoid(W, 1.0, 0.0, -3.0, 1.0, 0.0, R_AVOID, K_AVOID, V_MAX)
    assert math.hypot(vx, vy) == pytest.approx(V_MAX, abs=1e-12)
    assert vx > 0 and vy > 0


def test_avoid_head_on_goes_counter_clockwise():
    """Head-on at (1.5, 0), d = 0.5 = r_avoid / 2 (s = 1/2): no lean, so counter-clockwise:
    v = (1 - s) v_n n + s ||v|| t + k_avoid s n = (-0.5 + 0.25, 0.5)."""
    W = world_of(circle(0.0, 0.0, 1.0))
    assert ob.avoid(W, 1.5, 0.0, -1.0, 0.0, 0.0, R_AVOID, K_AVOID, V_MAX) == \
        pytest.approx((-0.25, 0.5, 1.0), abs=1e-12)
    # from the other side, head-on too: counter-clockwise is now -y
    assert ob.avoid(W, -1.5, 0.0, 1.0, 0.0, 0.0, R_AVOID, K_AVOID, V_MAX) == \
        pytest.approx((0.25, -0.5, 1.0), abs=1e-12)


def test_avoid_chooses_the_side_the_velocity_leans_to():
    W = world_of(circle(0.0, 0.0, 1.0))
    vx, vy, side = ob.avoid(W, 1.0, 0.0, -1.0, -0.3, 0.0, R_AVOID, 0.0, V_MAX)
    assert (vx, vy, side) == pytest.approx((0.0, -math.hypot(1.0, 0.3), -1.0), abs=1e-12)


def test_avoid_keeps_the_remembered_side_against_the_lean():
    """Remembered clockwise, leaning counter-clockwise: the vehicle keeps going clockwise
    (the lean against the side is dropped), and the side is returned."""
    W = world_of(circle(0.0, 0.0, 1.0))
    vx, vy, side = ob.avoid(W, 1.0, 0.0, -1.0, 0.3, -1.0, R_AVOID, 0.0, V_MAX)
    assert (vx, vy, side) == pytest.approx((0.0, -math.hypot(1.0, 0.3), -1.0), abs=1e-12)
    vx, vy, side = ob.avoid(W, 1.5, 0.0, -1.0, 0.3, -1.0, R_AVOID, 0.0, V_MAX)
    # s = 1/2: (1 - s) v_n n + (s ||v|| + (1 - s) max(l, 0)) t, l = v . t = -0.3 < 0
    assert (vx, vy, side) == pytest.approx((-0.5, -0.5 * math.hypot(1.0, 0.3), -1.0),
                                           abs=1e-12)


def test_avoid_keeps_the_side_while_near_and_drops_it_when_far():
    W = world_of(circle(0.0, 0.0, 1.0))
    # near, moving away: v is only pushed off, the side is kept
    vx, vy, side = ob.avoid(W, 1.5, 0.0, 1.0, 0.0, -1.0, R_AVOID, K_AVOID, V_MAX)
    assert (vx, vy, side) == pytest.approx((1.25, 0.0, -1.0), abs=1e-12)
    assert ob.avoid(W, 1.5, 0.0, 1.0, 0.0, 0.0, R_AVOID, K_AVOID, V_MAX)[2] == 0.0
    # far: no side
    assert ob.avoid(W, 2.5, 0.0, -1.0, 0.0, -1.0, R_AVOID, K_AVOID, V_MAX) == (-1.0, 0.0, 0.0)


def test_avoid_pushes_out_of_the_pocket_of_a_non_convex_polygon():
    """In the U's pocket (inside its hull, 0.5 below the hull's top edge): at rest, the
    push k_avoid n out through the pocket's mouth."""
    W = world_of(polygon(*U_SHAPE))
    assert ob.avoid(W, 0.0, 2.5, 0.0, 0.0, 0.0, R_AVOID, K_AVOID, V_MAX) == \
        pytest.approx((0.0, K_AVOID, 0.0), abs=1e-12)


@pytest.mark.parametrize("name", POLYGONS, ids=list(POLYGONS))
@quick
@given(k=st.integers(0, 9), f=st.floats(0.01, 0.99), heading=st.floats(0.0, 2 * math.pi),
       speed=st.floats(0.01, 1.9), side=st.sampled_from([0.0, 1.0, -1.0]))
def test_avoid_at_the_hull_has_no_inward_component_and_keeps_the_speed(
        name, k, f, heading, speed, side):
    """On an edge of the hull (s = 1), with k_avoid = 0, n the edge's outward normal: a
    velocity into the hull is turned along it at the same speed, to the side passed, or
    else to the side it leans to; one out of it is unchanged, and so is the side."""
    W = world_of(polygon(*POLYGONS[name]))
    (px, py), (nx, ny) = edge_point(W[ob.HULL], k, f)
    vx, vy = speed * math.cos(heading), speed * math.sin(heading)
    vn = vx * nx + vy * ny
    assume(abs(vn) > 1e-6)
    wx, wy, out = ob.avoid(W, px, py, vx, vy, side, R_AVOID, 0.0, V_MAX)
    if vn < 0:
        lean = 1.0 if vx * -ny + vy * nx >= 0 else -1.0
        assert out == (side if side != 0.0 else lean)
        assert (wx, wy) == pytest.approx((out * -ny * speed, out * nx * speed), abs=1e-9)
    else:
        assert (wx, wy, out) == pytest.approx((vx, vy, side), abs=1e-12)


# --------------------------------------------------------------------- push_out


def test_push_out_of_a_disc_centre_goes_along_x():
    W = world_of(circle(1.0, 2.0, 0.5))
    assert ob.push_out(W, 1.0, 2.0, SKIN) == pytest.approx((1.5 + SKIN, 2.0), abs=1e-12)


def test_push_out_from_near_a_wall_to_a_skin_off_it():
    W = world_of(polygon(*WALL))
    assert ob.push_out(W, 0.5, 0.0002, SKIN) == pytest.approx((0.5, SKIN), abs=1e-12)
    assert ob.push_out(W, 0.5, -0.3, SKIN) == pytest.approx((0.5, SKIN), abs=1e-12)


def test_push_out_leaves_a_point_clear_of_obstacles():
    W = world_of(polygon(*WALL))
    assert ob.push_out(W, 0.5, 0.002, SKIN) == (0.5, 0.002)
    assert ob.push_out(world_of(), 0.5, -0.3, SKIN) == (0.5, -0.3)


@pytest.mark.parametrize("name", POLYGONS, ids=list(POLYGONS))
@quick
@given(px=coord, py=coord)
def test_push_out_of_a_polygon_ends_a_skin_off_it(name, px, py):
    W = world_of(polygon(*POLYGONS[name]))
    poly = Polygon(POLYGONS[name])
    assume(poly.exterior.distance(Point(px, py)) > 1e-9)    # on an edge: the next test
    x, y = ob.push_out(W, px, py, SKIN)
    assert not poly.contains(Point(x, y)), (px, py, x, y)
    assert poly.exterior.distance(Point(x, y)) >= SKIN * (1 - 1e-6), (px, py, x, y)


@pytest.mark.parametrize("name", POLYGONS, ids=list(POLYGONS))
@quick
@given(k=st.integers(0, 9), f=st.floats(0.01, 0.99))
def test_push_out_from_a_point_of_an_edge_goes_a_skin_along_its_normal(name, k, f):
    W = world_of(polygon(*POLYGONS[name]))
    (px, py), (nx, ny) = edge_point(W[ob.VERT], k, f)
    x, y = ob.push_out(W, px, py, SKIN)
    assert (x, y) == pytest.approx((px + SKIN * nx, py + SKIN * ny), abs=1e-9), (px, py)


#: a block with a narrow V notch cut down from its top to the tip (0, 0.5)
NOTCH = [(-2.0, 0.0), (2.0, 0.0), (2.0, 3.0), (0.1, 3.0), (0.0, 0.5), (-0.1, 3.0),
         (-2.0, 3.0)]


@pytest.mark.parametrize("p", [(0.1, 0.44), (0.0646, 0.34), (-0.12, 0.45)])
def test_push_out_from_below_a_narrow_notch_ends_outside(p):
    """Inside the block, below the notch's tip: the nearest surface point is the tip,
    and one skin past it lies in the solid beside the notch (4e-5 m wide there)."""
    W = world_of(polygon(*NOTCH))
    poly = Polygon(NOTCH)
    x, y = ob.push_out(W, *p, SKIN)
    assert not poly.contains(Point(x, y)), (x, y)
    assert poly.exterior.distance(Point(x, y)) >= SKIN / 4, (x, y)


@pytest.mark.slow  # 20,000 points a seed against shapely
@pytest.mark.parametrize("seed", SEEDS)
def test_push_out_in_a_random_field_ends_outside(seed):
    """Points inside or within 5 cm of the obstacles of a generated field (off their
    boundaries): each ends outside every obstacle, at least skin / 4 off."""
    cfg = field_config(seed)
    W, obs = world.arrays(cfg), ordered(cfg)
    rng = np.random.default_rng(seed)
    n = 0
    for px, py in rng.uniform(-10, 10, size=(20000, 2)):
        ds = [signed_distance(o, px, py) for o in obs]
        if min(ds) > 0.05 or min(abs(d) for d in ds) < 1e-9:
            continue
        n += 1
        x, y = ob.push_out(W, px, py, SKIN)
        assert min(signed_distance(o, x, y) for o in obs) >= SKIN / 4, ((px, py), (x, y))
    assert n > 1000


@quick
@given(px=coord, py=coord)
def test_push_out_of_overlapping_discs_ends_outside_both(px, py):
    """Two listed discs that overlap (world.check accepts them): a point in both ends
    outside both."""
    W = world_of(circle(-0.5, 0.0, 1.0), circle(0.9, 0.0, 0.5))
    x, y = ob.push_out(W, px, py, SKIN)
    assert math.hypot(x + 0.5, y) >= 1.0 + SKIN * (1 - 1e-6), (px, py, x, y)
    assert math.hypot(x - 0.9, y) >= 0.5 + SKIN * (1 - 1e-6), (px, py, x, y)


def test_give_way_takes_the_other_side_only_when_near_and_opposite():
    # k at the origin goes round counter-clockwise (+1); l, 0.3 m off, clockwise (-1)
    assert ob.give_way(1.0, 0.0, 0.0, 0.3, 0.0, -1.0, 0.35) == -1.0
    assert ob.give_way(1.0, 0.0, 0.0, 0.3, 0.0, -1.0, 0.29) == 1.0     # beyond reach
    assert ob.give_way(1.0, 0.0, 0.0, 0.3, 0.0, 1.0, 0.35) == 1.0      # the same way
    assert ob.give_way(1.0, 0.0, 0.0, 0.3, 0.0, 0.0, 0.35) == 1.0      # l near none
    assert ob.give_way(0.0, 0.0, 0.0, 0.3, 0.0, -1.0, 0.35) == 0.0     # k near none
