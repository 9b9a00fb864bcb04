"""The links and sight lines the replay page draws: computed when the page is built with
the model's line-of-sight rule, checked here against shapely on a hand-built field."""

from __future__ import annotations

import numpy as np
import pytest
from shapely.geometry import LineString, Point, Polygon

from baitball.config import load_config
from baitball.viz.replay import _pair_lists, pairs_of, replay_html, sight_data
from baitball.viz.rundata import RunData

#: Two discs and two polygons (one not convex) in the middle of the arena, clear of the
#: paper's start grids.
FIELD = ("world.obstacles=[{kind: circle, center: [0.0, 0.0], radius: 1.0}, "
         "{kind: circle, center: [2.5, -1.5], radius: 0.6}, "
         "{kind: polygon, points: [[1.0, 1.5], [3.0, 1.5], [2.0, 3.2]]}, "
         "{kind: polygon, points: [[-3.0, 1.0], [-1.0, 1.0], [-1.0, 3.0], [-2.0, 1.8], "
         "[-3.0, 3.0]]}]")
DISCS = [((0.0, 0.0), 1.0), ((2.5, -1.5), 0.6)]
POLYS = [[(1.0, 1.5), (3.0, 1.5), (2.0, 3.2)],
         [(-3.0, 1.0), (-1.0, 1.0), (-1.0, 3.0), (-2.0, 1.8), (-3.0, 3.0)]]
N, P, T = 9, 3, 60


def cut_by(a, b) -> bool:
    """Shapely's answer: a disc cuts a-b when the segment passes closer than its radius,
    a polygon when the segment meets its boundary."""
    seg = LineString([a, b])
    return any(Point(c).distance(seg) < r for c, r in DISCS) or \
        any(seg.intersects(Polygon(p).exterior) for p in POLYS)


def outside(pt) -> bool:
    return all(Point(c).distance(Point(pt)) > r + 0.05 for c, r in DISCS) and \
        not any(Polygon(p).buffer(0.05).contains(Point(pt)) for p in POLYS)


def scattered(rng, n):
    """``n`` points in [-4, 4]^2, none inside an obstacle (vehicles never are)."""
    out = []
    while len(out) < n:
        pt = rng.uniform(-4, 4, 2)
        if outside(pt):
            out.append(pt)
    return np.array(out)


def hand_run(occlusion=True) -> RunData:
    """A recorded run made by hand on :data:`FIELD`: positions scattered anew each frame,
    prey 0 killed from frame 20, prey 1 escaped from 30, the targets drawn at random."""
    cfg = load_config("paper", overrides=[f"prey.count={N}", f"predators.count={P}", FIELD,
                                          f"world.occlusion={str(occlusion).lower()}"])
    rng = np.random.default_rng(5)
    alive, esc = np.ones((T, N), bool), np.zeros((T, N), bool)
    alive[20:, 0] = False
    esc[30:, 1] = True
    tr = {"t": 0.1 * np.arange(T),
          "prey_pos": np.array([scattered(rng, N) for _ in range(T)]),
          "pred_pos": np.array([scattered(rng, P) for _ in range(T)]),
          "prey_alive": alive, "prey_escaped": esc,
          "pred_state": np.zeros((T, P), np.int8),
          "pred_target": rng.integers(-1, N, (T, P)),
          "arena": np.array([cfg.sim.arena]), "food": np.array(cfg.food.position, float)}
    tr["prey_pos"][~alive] = np.nan          # a killed prey's position is not recorded
    return RunData(path=None, trajectory=tr, summary={}, config=cfg)


def expected(pos, member, r):
    seen, hidden = [], 0
    for a in range(len(pos)):
        for b in range(a + 1, len(pos)):
            if member[a] and member[b] and np.hypot(*(pos[a] - pos[b])) <= r:
                if cut_by(pos[a], pos[b]):
                    hidden += 1
                else:
                    seen.append((a, b))
    return seen, hidden


def unpacked(a):
    import base64
    return np.frombuffer(base64.b64decode(a["b64"]), dtype="<" + a["dtype"]).reshape(a["shape"])


@pytest.fixture(scope="module")
def hand():
    run = hand_run()
    return run, sight_data(run)


def test_links_are_the_pairs_in_range_that_shapely_sees(hand):
    run, d = hand
    tr, cfg = run.trajectory, run.config
    hidden = unpacked(d["links_hidden"])
    n_seen = n_hidden = 0
    for j in range(T):
        active = tr["prey_alive"][j] & ~tr["prey_escaped"][j]
        member = active if active.any() else tr["prey_alive"][j]
        seen, cut = expected(tr["prey_pos"][j], member, cfg.prey.r_c)
        assert pairs_of(d["prey_links"], j) == seen, j
        assert hidden[j, 0] == cut, j
        seen_p, cut_p = expected(tr["pred_pos"][j], np.ones(P, bool), cfg.predators.r_comm)
        assert pairs_of(d["pred_links"], j) == seen_p, j
        assert hidden[j, 1] == cut_p, j
        assert all(a != 0 for a, _ in seen) or j < 20           # the killed prey is out
        n_seen, n_hidden = n_seen + len(seen) + len(seen_p), n_hidden + cut + cut_p
    assert n_seen > 100 and n_hidden > 100                    # both well represented


def test_sight_lines_are_cut_where_shapely_says(hand):
    run, d = hand
    tr = run.trajectory
    cut = unpacked(d["sight_cut"])
    want = np.zeros((T, P), np.uint8)
    live = np.zeros((T, P), bool)       # a target alive (a killed one has no position)
    for j in range(T):
        for q, k in enumerate(tr["pred_target"][j]):
            if k >= 0 and tr["prey_alive"][j, k]:
                live[j, q] = True
                want[j, q] = cut_by(tr["prey_pos"][j, k], tr["pred_pos"][j, q])
    np.testing.assert_array_equal(cut[live], want[live])
    assert live.sum() > 100 and 0.15 < want[live].mean() < 0.85


def test_without_occlusion_nothing_is_hidden():
    run = hand_run(occlusion=False)
    d = sight_data(run)
    tr, cfg = run.trajectory, run.config
    assert not unpacked(d["links_hidden"]).any() and not unpacked(d["sight_cut"]).any()
    for j in (0, 25, 45):
        pos = tr["pred_pos"][j]
        want = [(a, b) for a in range(P) for b in range(a + 1, P)
                if np.hypot(*(pos[a] - pos[b])) <= cfg.predators.r_comm]
        assert pairs_of(d["pred_links"], j) == want


@pytest.mark.parametrize("n, per_frame", [(6, 4), (300, 40)])   # bits, then codes
def test_pair_lists_round_trip(n, per_frame):
    rng = np.random.default_rng(n)
    lists = []
    for _ in range(25):
        a = rng.integers(0, n - 1, per_frame)
        b = a + 1 + (rng.integers(0, n, per_frame) % (n - 1 - a))
        lists.append(sorted({(int(x), int(y)) for x, y in zip(a, b)}))
    lists[3] = []
    enc = _pair_lists(lists, n)
    assert ("bits" in enc) == (n == 6)
    assert [pairs_of(enc, j) for j in range(25)] == lists


def test_the_page_holds_no_rule_of_its_own(hand):
    run, _ = hand
    html = replay_html(run)
    for rule in ("function hidden", "function crosses", "Math.hypot(pos[a][0]"):
        assert rule not in html
    assert "D.seen.prey_links" in html and "D.seen.sight_cut" in html
