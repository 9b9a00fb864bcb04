"""The obstacles and the moving food in the frames, the animation and the replay data.

What is drawn is read back from the matplotlib artists and the page's data and held
against the configuration's obstacles (:func:`baitball.world.obstacles`) and the
trajectory's food positions; a static food and no obstacles give the figures of before,
byte for byte.
"""

import base64
import io
import json
import re

import numpy as np
import pytest
from matplotlib.colors import to_rgba
from matplotlib.patches import Circle, Polygon, Rectangle

from baitball.config import CircleObstacle, PolygonObstacle
from baitball.viz.animation import Renderer, sample
from baitball.viz.arena import food_moves, food_positions, obstacle_patches
from baitball.viz.frames import event_frames, frames_figure
from baitball.viz.replay import POSITION_SCALE, replay_data, replay_html
from baitball.viz.rundata import load_run
from baitball.viz.style import FOOD_COLOR, OBSTACLE_COLOR, save_figure
from baitball.world import obstacles as world_obstacles, occluding


def unpack(d):
    """An embedded array decoded as the page decodes it (as in test_replay.py)."""
    raw = np.frombuffer(base64.b64decode(d["b64"]), dtype="<" + d["dtype"]).astype(float)
    return (raw / d["scale"]).reshape(d["shape"])


def embedded(html):
    m = re.search(r'<script id="bb-data" type="application/json">(.*?)</script>', html, re.S)
    return json.loads(m.group(1))

DISC = CircleObstacle(center=(2.0, -1.0), radius=0.75)
QUAD = PolygonObstacle(points=((-4.0, 1.0), (-2.0, 1.5), (-2.5, 3.0), (-4.5, 2.5)))
OBS = (DISC, QUAD)


def moving(tiny):
    """``tiny`` with a food moving on a line, 0.4 m a frame."""
    T = len(tiny["t"])
    tiny["food_pos"] = np.array([5.0, 5.0]) + np.outer(np.arange(T), [-0.4, 0.2])
    return tiny


def obstacle_artists(ax):
    """The obstacle patches of an axes (every patch but the arena and the orbit)."""
    return [p for p in ax.patches if not isinstance(p, Rectangle)
            and to_rgba(p.get_facecolor()) == to_rgba(OBSTACLE_COLOR)]


def check_obstacles(patches, obs):
    assert len(patches) == len(obs)
    for p, ob in zip(patches, obs):
        if isinstance(ob, CircleObstacle):
            assert isinstance(p, Circle)
            assert p.center == pytest.approx(ob.center) and p.radius == ob.radius
        else:
            assert isinstance(p, Polygon)
            xy = p.get_xy()          # closed: the first point again at the end
            np.testing.assert_array_equal(xy[:-1], np.asarray(ob.points))
            np.testing.assert_array_equal(xy[-1], xy[0])
        assert to_rgba(p.get_facecolor()) == to_rgba(OBSTACLE_COLOR)
        assert p.get_fill()


def food_lines(ax):
    """The food's star marker and dashed track lines of an axes."""
    lines = [ln for ln in ax.lines if to_rgba(ln.get_color()) == to_rgba(FOOD_COLOR)
             and len(ln.get_xdata())]
    stars = [ln for ln in lines if ln.get_marker() == "*"]
    tracks = [ln for ln in lines if ln.get_linestyle() == "--"]
    return stars, tracks


def png(fig):
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=60, metadata={"Software": None})
    return buf.getvalue()


# -- the helpers --------------------------------------------------------------------------

def test_obstacle_patches_are_the_obstacles():
    check_obstacles(obstacle_patches(OBS), OBS)
    a, b = obstacle_patches(OBS), obstacle_patches(OBS)
    assert a[0] is not b[0]               # fresh patches: one axes each
    assert obstacle_patches(()) == []


def test_food_positions_fall_back_to_the_constant_food(tiny):
    fp = food_positions(tiny)
    assert fp.shape == (6, 2) and (fp == [5.0, 5.0]).all() and not food_moves(tiny)
    moving(tiny)
    np.testing.assert_array_equal(food_positions(tiny), tiny["food_pos"])
    assert food_moves(tiny)
    tiny["food_pos"] = np.tile([5.0, 5.0], (6, 1))
    assert not food_moves(tiny)


# -- the frames ---------------------------------------------------------------------------

def test_every_frame_draws_the_obstacles(tiny):
    fig, picks = frames_figure(tiny, obstacles=OBS)
    assert len(fig.axes) == 8
    for ax in fig.axes:
        check_obstacles(obstacle_artists(ax), OBS)
        # beneath the trails and the vehicles
        assert all(p.get_zorder() < min(ln.get_zorder() for ln in ax.lines)
                   for p in obstacle_artists(ax))
    labels = [t.get_text() for t in fig.legends[0].get_texts()]
    assert labels[-1] == "obstacle" and "food track" not in labels


def test_frames_draw_the_food_where_it_is_and_its_track(tiny):
    moving(tiny)
    fig, picks = frames_figure(tiny)
    for ax, (_, i) in zip(fig.axes, picks):
        stars, tracks = food_lines(ax)
        assert len(stars) == 1 and len(tracks) == 1
        np.testing.assert_array_equal(np.ravel(stars[0].get_xydata()), tiny["food_pos"][i])
        np.testing.assert_array_equal(tracks[0].get_xydata(), tiny["food_pos"])
    # the frames picked are different moments: the star moves between them
    idx = [i for _, i in picks]
    assert len({tuple(tiny["food_pos"][i]) for i in idx}) == len(set(idx)) > 1
    assert "food track" in [t.get_text() for t in fig.legends[0].get_texts()]


def test_a_static_food_and_no_obstacles_draw_as_before(tiny):
    fig, picks = frames_figure(tiny)
    for ax in fig.axes:
        stars, tracks = food_lines(ax)
        assert tracks == [] and obstacle_artists(ax) == []
        np.testing.assert_array_equal(np.ravel(stars[0].get_xydata()), tiny["food"])
    assert "obstacle" not in [t.get_text() for t in fig.legends[0].get_texts()]
    # a recorded food_pos that stays put is the same figure as the constant food
    still = dict(tiny, food_pos=np.tile(tiny["food"], (len(tiny["t"]), 1)))
    assert png(frames_figure(still)[0]) == png(fig)
    assert png(frames_figure(tiny, obstacles=OBS)[0]) != png(fig)


# -- the animation ------------------------------------------------------------------------

def test_the_animated_food_moves_and_the_obstacles_stay(tiny):
    moving(tiny)
    r = Renderer(tiny, r2=2.5, size=160, obstacles=OBS)
    check_obstacles(obstacle_artists(r.ax), OBS)
    for tau in (0.0, 0.3, 1.25, 2.5):
        s = r.draw(tau)
        expected = np.array([5.0, 5.0]) + tau / 0.5 * np.array([-0.4, 0.2])   # linear
        np.testing.assert_allclose(s["food"], expected, atol=1e-12)
        np.testing.assert_allclose(np.ravel(r.food.get_xydata()), expected, atol=1e-12)
    labels = [t.get_text() for t in r.fig.legends[0].get_texts()]
    assert labels[-1] == "obstacle"


def test_the_animated_static_food_stays_and_no_obstacle_is_drawn(tiny):
    r = Renderer(tiny, r2=2.5, size=160)
    assert obstacle_artists(r.ax) == []
    for tau in (0.0, 1.3, 2.5):
        assert sample(tiny, tau)["food"].tolist() == [5.0, 5.0]
        r.draw(tau)
        assert np.ravel(r.food.get_xydata()).tolist() == [5.0, 5.0]
    still = dict(tiny, food_pos=np.tile(tiny["food"], (len(tiny["t"]), 1)))
    assert (Renderer(still, r2=2.5, size=160).render(1.3) == r.render(1.3)).all()


# -- the run with obstacles ---------------------------------------------------------------

@pytest.fixture(scope="module")
def obstacle_run(obstacle_run_dir):
    return load_run(obstacle_run_dir)


@pytest.mark.slow  # the obstacle run: a `baitball run` with its figures
def test_the_obstacle_run_draws_its_obstacles_in_every_frame(obstacle_run, tmp_path):
    obs = world_obstacles(obstacle_run.config)
    assert len(obs) == 7 and occluding(obstacle_run.config)
    fig, picks = frames_figure(obstacle_run.trajectory, obstacles=obs)
    assert [i for _, i in picks] == [i for _, i in event_frames(obstacle_run.trajectory)]
    for ax in fig.axes:
        check_obstacles(obstacle_artists(ax), obs)
    save_figure(fig, tmp_path / "frames.svg")
    assert (tmp_path / "frames.svg").read_text().count(OBSTACLE_COLOR) >= 8 * len(obs)


@pytest.mark.slow  # the obstacle run: a `baitball run` with its figures
def test_the_page_carries_the_obstacles(obstacle_run):
    obs = world_obstacles(obstacle_run.config)
    d = embedded(replay_html(obstacle_run))
    discs = [o for o in obs if isinstance(o, CircleObstacle)]
    polys = [o for o in obs if isinstance(o, PolygonObstacle)]
    assert len(d["obstacles"]["discs"]) == len(discs) >= 2
    assert len(d["obstacles"]["polygons"]) == len(polys) >= 1
    assert d["obstacles"]["discs"] == [[*o.center, o.radius] for o in discs]
    assert d["obstacles"]["polygons"] == [[list(p) for p in o.points] for o in polys]
    assert d["obstacles"]["discs"][0] == [-6.8, -7.2, 0.3]        # the listed one first
    assert d["occlusion"] is True
    assert d["colors"]["obstacle"] == OBSTACLE_COLOR
    assert "food_pos" not in d["arrays"] and d["food"] == [6.0, 6.0]   # a static food


def test_the_page_of_a_run_without_obstacles_has_none(paper):
    d = replay_data(paper)
    assert d["obstacles"] == {"discs": [], "polygons": []} and d["occlusion"] is False
    assert "food_pos" not in d["arrays"]


@pytest.mark.slow  # the obstacle run: a `baitball run` with its figures
def test_the_page_carries_a_moving_food(obstacle_run):
    from dataclasses import replace
    tr = dict(obstacle_run.trajectory)
    T = len(tr["t"])
    tr["food_pos"] = np.array([6.0, 6.0]) + np.outer(np.linspace(0, 1, T), [-3.0, 1.0])
    d = replay_data(replace(obstacle_run, trajectory=tr))
    fp = unpack(d["arrays"]["food_pos"])
    assert fp.shape == (T, 2)
    assert np.abs(fp - tr["food_pos"]).max() <= 0.5 / POSITION_SCALE + 1e-12
