"""Obstacles in the observations and the global state: closed forms, a shapely reference,
the spaces and the API checkers with a generated field."""

from __future__ import annotations

import math

import gymnasium
import numpy as np
import pytest
import shapely
from shapely.ops import nearest_points
from gymnasium.utils.env_checker import check_env
from pettingzoo.test import parallel_api_test, parallel_seed_test

from baitball import world
from baitball.config import CircleObstacle
from baitball.envs import HuntVectorEnv, parallel_env
from baitball.envs.observations import (K_OBSTACLES, ObsSpec, hide_unseen, obstacle_block,
                                       obstacle_state)

from envhelpers import SMALL, small_config

KW = {k.replace(".", "__"): v for k, v in SMALL.items()}
FIELD = {**KW, "world__field__count": 6}
DISC = {"kind": "circle", "center": [3.0, 0.0], "radius": 1.0}
SQUARE = {"kind": "polygon", "points": [[-1.0, 4.0], [1.0, 4.0], [1.0, 6.0], [-1.0, 6.0]]}


def hand_built(*obstacles):
    return small_config(**{"world.obstacles": list(obstacles)})


def block(cfg, points, r=10.0, k=3):
    """(n, k, 4) obstacle block of the points with one range."""
    pts = np.asarray(points, dtype=float).reshape(-1, 2)
    return obstacle_block(cfg, pts, np.full(len(pts), r), k).reshape(len(pts), k, 4)


def test_disc_closed_form():
    cfg = hand_built(DISC)
    out = block(cfg, [(0.0, 0.0), (3.5, 0.0), (3.0, 4.0)])
    np.testing.assert_allclose(out[0, 0], [2.0, 0.0, 2.0, 1.0])       # outside, towards +x
    np.testing.assert_allclose(out[1, 0], [0.5, 0.0, -0.5, 1.0])      # inside: out to the surface
    np.testing.assert_allclose(out[2, 0], [0.0, -3.0, 3.0, 1.0])
    np.testing.assert_array_equal(out[:, 1:], 0.0)                    # one obstacle: padding


@pytest.mark.parametrize("square", [SQUARE, {**SQUARE, "points": SQUARE["points"][::-1]}],
                         ids=["counter-clockwise", "clockwise"])
def test_square_closed_form(square):
    cfg = hand_built(square)
    out = block(cfg, [(0.0, 0.0), (2.0, 7.0), (0.0, 5.5), (3.0, 5.0)])[:, 0]
    s2 = math.sqrt(2.0)
    np.testing.assert_allclose(out, [[0.0, 4.0, 4.0, 1.0],             # below: to the edge
                                     [-1.0, -1.0, s2, 1.0],            # off a corner
                                     [0.0, 0.5, -0.5, 1.0],            # inside, near the top
                                     [-2.0, 0.0, 2.0, 1.0]], atol=1e-12)


def test_order_range_and_padding():
    cfg = hand_built(SQUARE, DISC)
    o = (0.0, 0.0)
    np.testing.assert_allclose(block(cfg, o)[0], [[2, 0, 2, 1], [0, 4, 4, 1], [0, 0, 0, 0]])
    np.testing.assert_allclose(block(cfg, o, k=1)[0], [[2, 0, 2, 1]])
    np.testing.assert_allclose(block(cfg, o, r=3.0)[0], [[2, 0, 2, 1], [0] * 4, [0] * 4])
    np.testing.assert_allclose(block(cfg, o, r=4.0)[0, 1], [0, 4, 4, 1])   # at the range
    np.testing.assert_array_equal(block(cfg, o, r=1.5), 0.0)
    np.testing.assert_array_equal(block(small_config(), [o, (5.0, 5.0)]), 0.0)


def test_ranges_per_point_and_batch_shape():
    cfg = hand_built(SQUARE, DISC)
    pos = np.zeros((2, 3, 2))
    r = np.array([1.0, 3.0, 5.0])                  # one range per agent, broadcast over B
    out = obstacle_block(cfg, pos, r, 2)
    assert out.shape == (2, 3, 8)
    np.testing.assert_array_equal(out[:, 0], 0.0)
    np.testing.assert_allclose(out[:, 1], [[2, 0, 2, 1, 0, 0, 0, 0]] * 2)
    np.testing.assert_allclose(out[:, 2], [[2, 0, 2, 1, 0, 4, 4, 1]] * 2)


def reference_block(obstacles, p, r, k):
    """The documented block of the point ``p``, obstacle by obstacle with shapely."""
    rows = []
    for ob in obstacles:
        if isinstance(ob, CircleObstacle):
            c = np.asarray(ob.center)
            d = math.hypot(*(p - c))
            q = c + (p - c) * (ob.radius / d)
            rows.append((d - ob.radius, *(q - p)))
            continue
        poly, pt = world.shape(ob), shapely.Point(p)
        q = np.asarray(nearest_points(poly.exterior, pt)[0].coords[0])
        d = poly.exterior.distance(pt)
        rows.append((-d if poly.contains(pt) else d, *(q - p)))
    rows = sorted(row for row in rows if row[0] <= r)[:k]
    out = np.zeros((k, 4))
    for j, (d, dx, dy) in enumerate(rows):
        out[j] = dx, dy, d, 1.0
    return out


def test_field_block_matches_shapely_reference():
    cfg = small_config(**{"world.field.count": 40, "sim.arena": 20.0,
                          "world.field.clearance": 0.3})
    obstacles = world.obstacles(cfg)
    assert len(obstacles) == 40
    pts = np.random.default_rng(1).uniform(-20.0, 20.0, size=(300, 2))
    for r, k in ((4.0, 3), (50.0, 5)):
        out = block(cfg, pts, r=r, k=k)
        for i, p in enumerate(pts):
            np.testing.assert_allclose(out[i], reference_block(obstacles, p, r, k), atol=1e-9)
    assert (out[:, :, 2] < 0).any()                # some points lie inside an obstacle


def test_env_observations_with_a_field():
    env = parallel_env(learners="all", **{**FIELD, "sim__t_max": 30.0})
    cfg, obstacles = env.cfg, world.obstacles(env.cfg)
    lay = env.observation_layout
    assert lay["obstacles"] == slice(50, 50 + 4 * K_OBSTACLES)
    assert env.observation_space("prey_0").shape == (50 + 4 * K_OBSTACLES,)
    obs, infos = env.reset(seed=3)
    seen = 0
    while env.agents:
        for a in env.agents:
            i = env.core.vehicles[env.possible_agents.index(a)]
            r = cfg.predators.r_sense if a.startswith("predator") else cfg.prey.r_d
            ref = reference_block(obstacles, env.core.st.pos[0, i], r, K_OBSTACLES)
            got = obs[a][lay["obstacles"]].reshape(K_OBSTACLES, 4)
            np.testing.assert_allclose(got, ref, atol=1e-5)
            assert obs[a] in env.observation_space(a)
            seen += int(a.startswith("prey") and got[0, 3] == 1.0)
        obs, *_, infos = env.step({a: infos[a]["builtin_action"] for a in env.agents})
    assert seen > 0                                # some prey passed close to an obstacle


def test_layout_without_obstacles_is_unchanged():
    env = parallel_env(learners="all", **KW)
    assert env.observation_layout["obstacles"] == slice(50, 50)
    assert env.observation_space("prey_0").shape == (50,)
    assert env.state_space.shape == (7 * 9 + 1,)
    padded = parallel_env(learners="all", k_obstacles=2, **KW)
    assert padded.observation_space("prey_0").shape == (58,)
    obs, _ = padded.reset(seed=0)
    ref, _ = env.reset(seed=0)
    for a in env.possible_agents:
        np.testing.assert_array_equal(obs[a][:50], ref[a])
        np.testing.assert_array_equal(obs[a][50:], 0.0)
        assert obs[a] in padded.observation_space(a)
    none = parallel_env(learners="all", k_obstacles=0, **FIELD)
    assert none.observation_space("prey_0").shape == (50,)


def test_spec_resolution_and_bounds():
    cfg = small_config(**{"world.field.count": 6})
    assert ObsSpec().for_world(cfg).k_obstacles == K_OBSTACLES
    assert ObsSpec().for_world(small_config()).k_obstacles == 0
    assert ObsSpec(k_obstacles=5).for_world(small_config()).k_obstacles == 5
    spec = ObsSpec(k_prey=1, k_predators=1, k_obstacles=2)
    assert spec.dim == 8 + 5 * 2 + 7 + 4 * 2
    low, high = spec.bounds()
    present = np.array([spec.dim - 5, spec.dim - 1])
    assert np.all(low[present] == 0.0) and np.all(high[present] == 1.0)
    assert np.isinf(high[spec.dim - 8:spec.dim - 5]).all()
    with pytest.raises(ValueError, match="k_obstacles"):
        ObsSpec(k_obstacles=-1)
    with pytest.raises(ValueError, match="k_obstacles"):
        parallel_env(k_obstacles=1.5, **KW)


def test_state_holds_the_obstacles():
    cfg = hand_built(SQUARE, DISC)                 # config order: the square first
    env = parallel_env(cfg, learners="predators")
    assert env.state_space.shape == (7 * 9 + 1 + 4 * 2,)
    env.reset(seed=0)
    s = env.state()
    np.testing.assert_allclose(s[-8:], [0.0, 5.0, math.sqrt(2.0), 2.0 / math.pi,
                                        3.0, 0.0, 1.0, 1.0], rtol=1e-6)
    assert s in env.state_space
    low, high = env.state_space.low[-8:], env.state_space.high[-8:]
    A = cfg.sim.arena
    np.testing.assert_array_equal(low, [-A, -A, 0, 0] * 2)
    np.testing.assert_array_equal(high, [A, A, 2 * A, 1] * 2)
    env.step({})
    np.testing.assert_array_equal(env.state()[-8:], s[-8:])
    assert obstacle_state(small_config()).size == 0


def test_state_of_a_field_in_its_space():
    env = parallel_env(learners="all", **FIELD)
    obstacles = world.obstacles(env.cfg)
    env.reset(seed=1)
    s = env.state()
    assert s.shape == env.state_space.shape == (7 * 9 + 1 + 4 * len(obstacles),)
    assert s in env.state_space
    rows = s[7 * 9 + 1:].reshape(-1, 4)
    kinds = set()
    for (cx, cy, R, fill), ob in zip(rows, obstacles):
        kinds.add(ob.kind)
        if isinstance(ob, CircleObstacle):
            np.testing.assert_allclose([cx, cy, R, fill], [*ob.center, ob.radius, 1.0],
                                       rtol=1e-6)
            continue
        # a disc through the farthest vertex holds the polygon; fill is the share it covers
        far = np.hypot(*(np.asarray(ob.points) - (cx, cy)).T).max()
        np.testing.assert_allclose(far, R, rtol=1e-6)
        np.testing.assert_allclose(fill, world.shape(ob).area / (math.pi * R * R), rtol=1e-5)
    assert kinds == {"circle", "polygon"}


@pytest.mark.parametrize("learners", ["predators", "all"])
def test_parallel_api_with_obstacles(learners):
    parallel_api_test(parallel_env(learners=learners, **FIELD), num_cycles=200)


def test_parallel_seed_with_obstacles():
    parallel_seed_test(lambda: parallel_env(learners="all", **FIELD))


@pytest.mark.parametrize("learners", ["predators", "prey_3"])
def test_gymnasium_check_env_with_obstacles(learners):
    env = gymnasium.make("baitball/Hunt-v0", learners=learners, **FIELD)
    check_env(env.unwrapped)
    env.close()


def test_vector_env_with_obstacles():
    envs = HuntVectorEnv(3, small_config(**{"world.field.count": 6}), learners="prey")
    D = 50 + 4 * K_OBSTACLES
    assert envs.single_observation_space.shape == (6 * (D + 1),)
    obs, _ = envs.reset(seed=0)
    envs.action_space.seed(0)
    for _ in range(20):
        assert obs in envs.observation_space
        obs, *_ = envs.step(envs.action_space.sample())



def _cut(ob, a, b, margin):
    """Does the segment a-b pass through obstacle ``ob`` deeper than ``margin`` (True),
    miss it by more than ``margin`` (False), or graze it (None)? Discs in closed form,
    polygons by shapely."""
    seg = shapely.LineString([a, b])
    if isinstance(ob, CircleObstacle):
        d = seg.distance(shapely.Point(ob.center)) - ob.radius    # < 0: through the disc
    else:
        poly = shapely.Polygon(ob.points)
        d = seg.distance(poly)
        if d == 0.0:
            d = -2.0 * margin if seg.intersects(poly.buffer(-margin)) else 0.0
    return True if d < -margin else False if d > margin else None


def test_hide_unseen_closed_form():
    cfg = hand_built(DISC)                      # the unit disc about (3, 0)
    pos = np.array([[0.0, 0.0], [6.0, 0.0], [0.0, 3.0], [6.0, 3.0], [3.0, -1.5]])
    ok = np.ones((1, 5, 5), dtype=bool)
    hide_unseen(world.arrays(cfg), pos[None], np.arange(5), ok)
    disc = CircleObstacle(center=(3.0, 0.0), radius=1.0)
    want = np.array([[not _cut(disc, a, b, 1e-3) for b in pos] for a in pos])
    assert (~want).sum() == 2 * 3                # 0-1, 1-4 and 0-4 cross it; the rest pass
    np.testing.assert_array_equal(ok[0], want)
    sub = np.ones((1, 2, 5), dtype=bool)         # a subset of observers: the same rows
    hide_unseen(world.arrays(cfg), pos[None], np.array([4, 1]), sub)
    np.testing.assert_array_equal(sub[0], want[[4, 1]])


def test_the_neighbour_blocks_list_only_what_an_obstacle_leaves_in_sight():
    far = {"obs_radius": 20.0}                # every pair in range: sight decides
    hidden = {}
    for occlusion in (None, False):
        off = {} if occlusion is None else {"world__occlusion": occlusion}
        env = parallel_env(learners="all", **{**FIELD, **far, **off})
        obstacles, lay = world.obstacles(env.cfg), env.observation_layout
        obs, infos = env.reset(seed=5)
        listed = hid = 0
        while env.agents:
            pos = env.core.st.pos[0]
            for a in env.agents:
                i = env.core.vehicles[env.possible_agents.index(a)]
                for name in ("prey", "predators"):
                    for dx, dy, _, _, present in obs[a][lay[name]].reshape(-1, 5):
                        if present:
                            b = pos[i] + (dx, dy)
                            listed += 1
                            hid += any(_cut(ob, pos[i], b, 1e-6) is True for ob in obstacles)
            obs, *_, infos = env.step({a: infos[a]["builtin_action"] for a in env.agents})
        assert listed > 0
        hidden[occlusion] = hid
    assert hidden[None] == 0          # occlusion (on with obstacles): nothing hidden is listed
    assert hidden[False] > 0          # off: the blocks list by range, hidden ones too
