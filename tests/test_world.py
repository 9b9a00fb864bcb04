"""The world's geometry (``baitball.world``): the checks refuse bad obstacles and a food
that leaves the arena, each with one line naming what is wrong; the seeded field keeps
its count, sizes, clearances, margin and keep-offs; the kernels' arrays."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
import shapely
from shapely.geometry import LineString, MultiPoint, Point, Polygon, box

from baitball import world
from baitball.config import CircleObstacle, ConfigError, PolygonObstacle, load_config
from baitball.models import obstacles as ob

ARENA = 10.0
#: the paper scenario's keep-off round a start position: 3 jitters and the skin
KEEP = 3 * 0.1 + 1e-3


def circle(x, y, r):
    return {"kind": "circle", "center": [x, y], "radius": r}


def polygon(*points):
    return {"kind": "polygon", "points": [list(p) for p in points]}


def config(*obstacles, overrides=()):
    items = list(overrides)
    if obstacles:
        items.append(f"world.obstacles={json.dumps(list(obstacles))}")
    return load_config("paper", overrides=items)


def refusal(*obstacles, overrides=()) -> str:
    """The message of the ConfigError the configuration raises (one line)."""
    with pytest.raises(ConfigError) as info:
        config(*obstacles, overrides=overrides)
    msg = str(info.value)
    assert "\n" not in msg and msg == msg.strip(), repr(msg)
    return msg


def exact_distance(a, b) -> float:
    """The distance between two obstacles, discs exact (not as world.shape's 64-gon)."""
    def geom(o):
        return (Point(o.center), o.radius) if isinstance(o, CircleObstacle) \
            else (Polygon(o.points), 0.0)
    (ga, ra), (gb, rb) = geom(a), geom(b)
    return max(ga.distance(gb) - ra - rb, 0.0)


def distance_to(o, g) -> float:
    """The distance from an obstacle (discs exact) to a shapely geometry."""
    if isinstance(o, CircleObstacle):
        return max(Point(o.center).distance(g) - o.radius, 0.0)
    return Polygon(o.points).distance(g)


# ---------------------------------------------------------------- accepted worlds


def test_a_world_of_listed_obstacles_is_accepted():
    cfg = config(circle(0.0, 0.0, 1.0), polygon((2, 2), (4, 2), (3, 4)),
                 polygon((-3, 2), (-1, 2), (-1, 4), (-2, 3), (-3, 4)))
    assert [o.kind for o in world.obstacles(cfg)] == ["circle", "polygon", "polygon"]


def test_a_polygon_given_clockwise_is_accepted():
    assert config(polygon((2, 2), (3, 4), (4, 2)))


def test_a_static_food_outside_the_arena_is_accepted():
    assert config(overrides=["food.position=[12, 0]"]).food.position == (12.0, 0.0)


def test_an_obstacle_just_clear_of_a_start_position_is_accepted():
    # the prey start (-4.8, -4.8) is the grid's corner: a disc 0.31 m off it
    x = -4.8 + 0.5 + KEEP + 0.009
    assert config(circle(x, -4.8, 0.5))


# --------------------------------------------------------------- refused polygons


def test_a_self_intersecting_polygon_is_refused_where_it_crosses():
    msg = refusal(polygon((0, 0), (2, 2), (2, 0), (0, 2)))
    assert msg == ("world.obstacles[0] (polygon): is not a simple polygon: it crosses "
                   "itself at (1, 1)")


def test_a_polygon_folding_back_on_itself_is_refused():
    msg = refusal(polygon((0, 0), (2, 0), (3, 0), (2, 0), (2, 2)))
    assert msg.startswith("world.obstacles[0] (polygon): is not a simple polygon")


def test_a_polygon_touching_itself_is_refused():
    msg = refusal(polygon((0, 0), (2, 0), (1, 1), (2, 2), (0, 2), (1, 1)))
    assert msg.startswith("world.obstacles[0] (polygon): is not a simple polygon")


@pytest.mark.parametrize("points", [
    [(0, 0), (1, 1), (2, 2)],                 # collinear
    [(0, 0), (1, 1), (3, 3), (2, 2)],         # collinear, out of order
    [(1, 1), (1, 1), (1, 1)],                 # one point repeated
    [(0, 0), (2, 0), (0, 0), (2, 0)],         # two points repeated
    [(0, 0), (1, 0), (0.5, 1e-13)],           # no area to speak of
], ids=["collinear", "collinear-unordered", "one-point", "two-points", "sliver"])
def test_a_degenerate_polygon_is_refused(points):
    msg = refusal(polygon(*points))
    assert msg.startswith("world.obstacles[0] (polygon): is degenerate: ")


def test_the_refusal_names_the_obstacle_by_its_index():
    msg = refusal(circle(0.0, 0.0, 1.0), polygon((2, 2), (4, 2), (3, 4)),
                  polygon((0, 3), (2, 5), (2, 3), (0, 5)))
    assert msg.startswith("world.obstacles[2] (polygon): is not a simple polygon")


# ------------------------------------------------------ refused: where it stands


@pytest.mark.parametrize("obstacle", [circle(9.8, 0.0, 1.0), circle(0.0, -9.5, 0.6),
                                      circle(30.0, 0.0, 1.0),
                                      polygon((9, 0), (11, 0), (11, 1), (9, 1))],
                         ids=["disc-across-edge", "disc-across-bottom", "disc-far-out",
                              "polygon-across-edge"])
def test_an_obstacle_outside_the_arena_is_refused(obstacle):
    msg = refusal(obstacle)
    assert msg == (f"world.obstacles[0] ({obstacle['kind']}): lies outside the arena "
                   "[-10, 10]^2")


def test_an_obstacle_over_a_prey_start_position_is_refused():
    msg = refusal(circle(-6.4, -6.4, 0.2))
    assert msg == ("world.obstacles[0] (circle): covers prey start position 5 at "
                   "(-6.4, -6.4) (an obstacle keeps 0.301 m off it, 3 x its start jitter)")


def test_an_obstacle_within_the_jitter_of_a_start_position_is_refused():
    # 0.25 m off the prey start (-4.8, -4.8): inside its keep-off of 0.301 m
    msg = refusal(circle(-4.8 + 0.75, -4.8, 0.5))
    assert msg.startswith("world.obstacles[0] (circle): covers prey start position 15 at "
                          "(-4.8, -4.8)")


def test_an_obstacle_over_a_predator_start_position_is_refused():
    msg = refusal(polygon((4.5, -5.5), (5.5, -5.5), (5.5, -4.5), (4.5, -4.5)))
    assert msg.startswith("world.obstacles[0] (polygon): covers predator start position 4 "
                          "at (5, -5)")


@pytest.mark.parametrize("obstacle", [circle(6.0, 6.0, 0.5), circle(6.3, 6.0, 0.5),
                                      polygon((6, 6), (7, 6), (7, 7)),
                                      polygon((5, 5), (7, 5), (7, 7), (5, 7))],
                         ids=["disc-centred", "disc", "polygon-with-it-on-a-vertex",
                              "polygon"])
def test_an_obstacle_over_the_food_is_refused(obstacle):
    msg = refusal(obstacle)
    assert msg == f"world.obstacles[0] ({obstacle['kind']}): covers the food at (6, 6)"


def test_a_disc_over_the_food_near_its_rim_is_refused():
    """The food 1 mm inside a unit disc, at a bearing halfway between two vertices of
    the 64-gon that world.shape draws the disc as (whose edge is 1.2 mm inside there)."""
    a = math.pi / 64
    x, y = 6.0 - 0.999 * math.cos(a), 6.0 - 0.999 * math.sin(a)
    msg = refusal(circle(x, y, 1.0))
    assert msg == "world.obstacles[0] (circle): covers the food at (6, 6)"


CIRCLING = ["food.position=[3, 0]", "food.motion.kind=circle", "food.motion.radius=3"]
WAYPOINTS = ["food.motion.kind=waypoints", "food.motion.waypoints=[[6, 0], [0, 0]]"]
LINEAR = ["food.motion.kind=linear", "food.motion.velocity=[-0.01, 0]"]   # to (3, 6)


@pytest.mark.parametrize("obstacle, motion, kind", [
    (circle(0.0, 3.0, 0.5), CIRCLING, "circle"),
    (polygon((-3.5, -0.5), (-2.5, -0.5), (-2.5, 0.5), (-3.5, 0.5)), CIRCLING, "circle"),
    (circle(6.0, 3.0, 0.5), WAYPOINTS, "waypoints"),
    (circle(3.0, 3.0, 0.5), WAYPOINTS, "waypoints"),        # the leg back to (6, 6)
    (polygon((2, -0.5), (3, -0.5), (2.5, 0.5)), WAYPOINTS, "waypoints"),
    (circle(4.5, 6.0, 0.3), LINEAR, "linear"),
], ids=["circle-disc", "circle-polygon", "waypoints-disc", "waypoints-loop-disc",
        "waypoints-polygon", "linear-disc"])
def test_an_obstacle_across_the_moving_foods_path_is_refused(obstacle, motion, kind):
    msg = refusal(obstacle, overrides=motion)
    assert msg == f"world.obstacles[0] ({obstacle['kind']}): lies across the food's path ({kind})"


def test_an_obstacle_beside_the_moving_foods_path_is_accepted():
    assert config(circle(0.0, 3.6, 0.5), overrides=CIRCLING)
    assert config(circle(6.7, 3.0, 0.5), overrides=WAYPOINTS)


def test_a_disc_across_the_foods_circle_between_its_drawn_vertices_is_refused():
    """A disc of 0.1 m reaching 3 mm inside the food's circle of 3 m, at a bearing
    halfway between two vertices of the 64-gon world.food_path draws it as (3.6 mm
    inside the circle there)."""
    a = math.pi / 64
    d = 3.0 + 0.1 - 0.003
    msg = refusal(circle(d * math.cos(a), d * math.sin(a), 0.1), overrides=CIRCLING)
    assert msg == "world.obstacles[0] (circle): lies across the food's path (circle)"


# ------------------------------------------------------- refused: the moving food


@pytest.mark.parametrize("motion, key", [
    (["food.motion.kind=circle", "food.motion.radius=12"], "food.motion.radius"),
    (["food.motion.kind=circle", "food.motion.center=[5, 0]", "food.motion.radius=5.5"],
     "food.motion.radius"),
    (["food.motion.kind=linear", "food.motion.velocity=[0.1, 0]"], "food.motion.velocity"),
    (["food.motion.kind=waypoints", "food.motion.waypoints=[[0, 0], [20, 0]]"],
     "food.motion.waypoints"),
    (["food.motion.kind=random-walk", "food.position=[12, 0]"], "food.position"),
], ids=["circle", "circle-off-centre", "linear", "waypoints", "random-walk"])
def test_a_moving_food_leaving_the_arena_is_refused_naming_its_key(motion, key):
    msg = refusal(overrides=motion)
    assert msg.startswith(f"{key}: ") and msg.endswith("[-10, 10]^2"), msg


def test_a_linear_food_staying_in_the_arena_until_t_max_is_accepted():
    # from (6, 6) at (0.01, 0) m/s: x = 9 at t_max = 300 s
    assert config(overrides=["food.motion.kind=linear", "food.motion.velocity=[0.01, 0]"])


# ------------------------------------------------------------------------ arrays


def test_arrays_orient_every_polygon_counter_clockwise_and_keep_its_vertices():
    clockwise = [(2, 2), (3, 4), (4, 2)]
    counter = [(-3, 2), (-1, 2), (-1, 4), (-2, 3), (-3, 4)]
    W = world.arrays(config(polygon(*clockwise), circle(0, 0, 1), polygon(*counter)))
    ptr = W[ob.PPTR]
    for j, pts in enumerate([clockwise, counter]):
        ring = W[ob.VERT][ptr[j]:ptr[j + 1]]
        assert Polygon(ring).exterior.is_ccw
        assert sorted(map(tuple, ring.tolist())) == sorted((float(x), float(y)) for x, y in pts)
    np.testing.assert_array_equal(W[ob.CIRC], [[0.0, 0.0, 1.0]])     # discs first
    np.testing.assert_array_equal(W[ob.BOX], [[-1, -1, 1, 1], [2, 2, 4, 4], [-3, 2, -1, 4]])


def test_arrays_hold_each_polygons_convex_hull_counter_clockwise():
    pts = [(-3, 2), (-1, 2), (-1, 4), (-2, 3), (-3, 4)]
    W = world.arrays(config(polygon(*pts[::-1])))
    hull = W[ob.HULL][W[ob.HPTR][0]:W[ob.HPTR][1]]
    assert Polygon(hull).exterior.is_ccw
    assert Polygon(hull).equals(MultiPoint(pts).convex_hull)


def test_arrays_grid_lists_every_obstacle_within_reach_of_each_cell():
    cfg = config(overrides=["world.field.count=12", "world.field.seed=3"])
    W, obs = world.arrays(cfg), world.obstacles(cfg)
    order = [o for o in obs if isinstance(o, CircleObstacle)] + \
        [o for o in obs if not isinstance(o, CircleObstacle)]
    x0, y0, cs, nx, ny = W[ob.GINFO]
    reach = ob.reach(1.0, 0.1, 1.3, 1e-3)
    start, items = W[ob.GSTART], W[ob.GITEMS]
    for j in range(int(ny)):
        for i in range(int(nx)):
            c = i + int(nx) * j
            cell = box(x0 + i * cs, y0 + j * cs, x0 + (i + 1) * cs, y0 + (j + 1) * cs)
            listed = set(items[start[c]:start[c + 1]].tolist())
            near = {k for k, o in enumerate(order) if distance_to(o, cell) <= reach}
            assert near <= listed, (i, j, near - listed)
            assert list(items[start[c]:start[c + 1]]) == sorted(listed)


# ------------------------------------------------------------------------- field


FIELD = ["world.field.count=12", "world.field.size=[0.4, 1.2]", "world.field.clearance=1",
         "world.field.margin=1"]
TIGHT = ["world.field.count=40", "world.field.size=[1.0, 1.5]",
         "world.field.clearance=0.05", "world.field.margin=1"]
SEEDS = range(6)


def field(seed, extra=(), base=FIELD):
    cfg = config(overrides=list(base) + [f"world.field.seed={seed}", *extra])
    return cfg, world.generate(cfg)


def test_field_is_deterministic_in_its_seed():
    cfg, obs = field(4)
    again = world.generate.__wrapped__(config(overrides=FIELD + ["world.field.seed=4"]))
    assert again == obs and world.obstacles(cfg) == obs


def test_field_differs_across_seeds():
    fields = [field(s)[1] for s in SEEDS]
    assert len({f for f in fields}) == len(fields)


@pytest.mark.parametrize("count", [0, 1, 7, 12])
def test_field_has_count_obstacles(count):
    _, obs = field(2, [f"world.field.count={count}"])
    assert len(obs) == count


@pytest.mark.parametrize("share, kinds", [(0.0, {"circle"}), (1.0, {"polygon"})])
def test_field_polygon_share_at_its_ends(share, kinds):
    _, obs = field(1, [f"world.field.polygons={share}"])
    assert {o.kind for o in obs} == kinds


def test_field_mixes_discs_and_polygons():
    kinds = [o.kind for s in SEEDS for o in field(s)[1]]
    assert 0.3 < kinds.count("polygon") / len(kinds) < 0.7


def centre_room(points, lo, hi):
    """Where a polygon's centre may lie, every vertex within [lo, hi] of it: the
    intersection of the annuli round its vertices (slightly widened: shapely's discs are
    polygons)."""
    room = None
    for p in points:
        ring = Point(p).buffer(hi * (1 + 1e-3), quad_segs=256).difference(
            Point(p).buffer(lo * (1 - 1e-3), quad_segs=256))
        room = ring if room is None else room.intersection(ring)
    return room


@pytest.mark.parametrize("seed", SEEDS)
def test_field_sizes_lie_in_the_size_range(seed):
    cfg, obs = field(seed)
    lo, hi = cfg.world.field.size
    for o in obs:
        if isinstance(o, CircleObstacle):
            assert lo <= o.radius <= hi
        else:
            assert 5 <= len(o.points) <= 9
            assert not centre_room(o.points, lo, hi).is_empty, o.points
            assert Polygon(o.points).is_valid


@pytest.mark.parametrize("seed", SEEDS)
@pytest.mark.parametrize("base", [FIELD, TIGHT], ids=["reef", "tight"])
def test_field_keeps_its_clearance_between_obstacles(seed, base):
    cfg, obs = field(seed, base=base)
    c = cfg.world.field.clearance
    for i, a in enumerate(obs):
        for b in obs[i + 1:]:
            assert exact_distance(a, b) >= c - 1e-9, (a, b, exact_distance(a, b))


@pytest.mark.parametrize("seed", SEEDS)
def test_field_keeps_its_margin_from_the_arena_edge(seed):
    cfg, obs = field(seed, ["world.field.margin=2.5"])
    inner = ARENA - 2.5
    for o in obs:
        if isinstance(o, CircleObstacle):
            assert max(abs(o.center[0]), abs(o.center[1])) + o.radius <= inner + 1e-12
        else:
            x0, y0, x1, y1 = Polygon(o.points).bounds
            assert max(-x0, -y0, x1, y1) <= inner + 1e-12


@pytest.mark.parametrize("seed", SEEDS)
def test_field_keeps_off_the_start_grids(seed):
    cfg, obs = field(seed)
    keep = KEEP + cfg.world.field.clearance
    for group, pts in world.start_positions(cfg):
        for o in obs:
            assert distance_to(o, MultiPoint(pts)) >= keep - 1e-9, (group, o)


@pytest.mark.parametrize("seed", SEEDS)
def test_field_keeps_off_the_food(seed):
    cfg, obs = field(seed)
    room = cfg.world.field.clearance + cfg.sim.food_tol
    for o in obs:
        assert distance_to(o, Point(cfg.food.position)) >= room - 1e-9, o


@pytest.mark.parametrize("seed", SEEDS)
def test_field_keeps_off_the_moving_foods_path(seed):
    cfg, obs = field(seed, WAYPOINTS)
    path = LineString([(6, 6), (6, 0), (0, 0), (6, 6)])
    for o in obs:
        assert distance_to(o, path) >= cfg.world.field.clearance - 1e-9, o


@pytest.mark.parametrize("seed", SEEDS)
def test_field_keeps_its_clearance_from_the_listed_obstacles(seed):
    listed = [circle(0.0, 0.0, 1.5), polygon((-4, 2), (-1, 2), (-1, 3), (-4, 3))]
    cfg = config(*listed, overrides=FIELD + [f"world.field.seed={seed}"])
    obs = world.obstacles(cfg)
    assert len(obs) == 2 + 12
    for a in obs[:2]:
        for b in obs[2:]:
            assert exact_distance(a, b) >= cfg.world.field.clearance - 1e-9, b


def test_field_too_many_obstacles_is_refused_naming_world_field():
    with pytest.raises(ConfigError) as info:
        config(overrides=["world.field.count=5", "world.field.clearance=8"])
    msg = str(info.value)
    assert "\n" not in msg
    assert msg.startswith("world.field: placed only ") and " of 5 obstacles " in msg


def test_field_of_obstacles_too_large_for_the_arena_is_refused_naming_world_field():
    with pytest.raises(ConfigError) as info:
        config(overrides=["world.field.count=1", "world.field.size=[9, 9.5]"])
    msg = str(info.value)
    assert "\n" not in msg
    assert msg.startswith("world.field: an obstacle of radius 9.5 m with margin 1 m does "
                          "not fit in the arena")


def test_field_generation_raises_the_same_error_when_called_directly():
    cfg = load_config("paper")
    bad = cfg.model_copy(update={"world": cfg.world.model_copy(update={
        "field": cfg.world.field.model_copy(update={"count": 5, "clearance": 8.0})})})
    with pytest.raises(ConfigError, match=r"^world\.field: placed only "):
        world.generate(bad)


def test_field_obstacles_are_the_configs_types():
    _, obs = field(0)
    assert all(isinstance(o, (CircleObstacle, PolygonObstacle)) for o in obs)
    assert shapely.union_all([world.shape(o) for o in obs]).area > 0


@pytest.mark.parametrize("count, cols", [(1, None), (6, 3), (16, 4), (17, None), (50, 7),
                                         (5, 9)])
def test_grid_corner_is_the_grids_farthest_point_on_each_axis(count, cols):
    from baitball.geometry import grid_corner, grid_positions
    for center in [(-6.0, -6.0), (5.0, 0.0), (0.0, 3.5)]:
        g = grid_positions(count, center, 0.8, cols)
        x, y = grid_corner(count, center, 0.8, cols)
        assert abs(x) == pytest.approx(np.abs(g[:, 0]).max())
        assert abs(y) == pytest.approx(np.abs(g[:, 1]).max())
