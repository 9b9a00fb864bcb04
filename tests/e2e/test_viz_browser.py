"""The replay page in a real headless Chromium (Debian's ``chromium``, via playwright).

The page is opened from a file URL; what it drew is read through its
``window.baitball.state()`` hook and checked against trajectory.npz; the controls are
used as a person would (click, keyboard); the frame rate is measured and printed.
scripts/install-browser.sh installs the browser (``make test`` runs it first).
"""

import io
import json
import shutil
import subprocess
import sys

import numpy as np
import pytest
from PIL import Image

from baitball.viz.style import ESCAPE_COLOR, STATE_COLORS

CHROMIUM_ARGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-quic",
                 "--no-first-run", "--disable-background-networking",
                 "--disable-component-update", "--disable-sync"]
TOL = 0.005 + 1e-6      # positions are stored in whole centimetres


def chromium_path():
    path = shutil.which("chromium")
    assert path, "Debian's chromium is missing: run scripts/install-browser.sh"
    return path


@pytest.fixture(scope="session")
def paper_dir(paper_run_dir):
    # tests/conftest.py: the session simulates the paper once, for tests/viz too
    return paper_run_dir


@pytest.fixture(scope="module")
def browser(tmp_path_factory):
    """One headless Chromium for the module's pages, on a fresh user-data-dir."""
    from playwright.sync_api import sync_playwright
    profile = tmp_path_factory.mktemp("chromium-profile")
    with sync_playwright() as p:
        ctx = p.chromium.launch_persistent_context(
            str(profile), executable_path=chromium_path(), headless=True,
            args=CHROMIUM_ARGS, viewport={"width": 1100, "height": 780})
        yield ctx
        ctx.close()


def open_replay(browser, run_dir, tmp_path_factory):
    """``baitball view`` of ``run_dir``, opened from its file URL: (page, log, path)."""
    out = tmp_path_factory.mktemp("replay") / "replay.html"
    r = subprocess.run([sys.executable, "-m", "baitball.cli", "view", str(run_dir),
                        "--out", str(out)], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    return open_page(browser, out)


def open_page(browser, out):
    """The page ``out`` opened from its file URL: (page, log, path)."""
    page = browser.new_page()
    log = {"errors": [], "requests": []}
    page.on("console", lambda m: m.type == "error" and log["errors"].append(m.text))
    page.on("pageerror", lambda e: log["errors"].append(str(e)))
    page.on("request", lambda q: log["requests"].append(q.url))
    page.goto(out.as_uri())
    page.wait_for_function("window.baitball !== undefined")
    return page, log, out


@pytest.fixture(scope="module")
def page_env(browser, paper_dir, tmp_path_factory):
    page, log, out = open_replay(browser, paper_dir, tmp_path_factory)
    yield page, log, out
    page.close()


@pytest.fixture(scope="module")
def run(paper_dir):
    with np.load(paper_dir / "trajectory.npz") as z:
        traj = {k: z[k] for k in z.files}
    return traj, json.loads((paper_dir / "summary.json").read_text())


def state(page):
    """What the page drew, once the redraw an input asked for has happened."""
    return page.evaluate("new Promise(done => requestAnimationFrame(() => "
                         "requestAnimationFrame(() => done(window.baitball.state()))))")


def expected_at(traj, tau):
    """Positions at time tau by linear interpolation between recorded steps."""
    t = traj["t"]
    j = int(np.clip(np.searchsorted(t, tau + 1e-9, side="right") - 1, 0, len(t) - 1))
    k = min(j + 1, len(t) - 1)
    f = 0.0 if k == j else float(np.clip((tau - t[j]) / (t[k] - t[j]), 0, 1))
    lerp = lambda a: a[j] + f * (a[k] - a[j])  # noqa: E731
    return j, lerp(traj["prey_pos"]), lerp(traj["pred_pos"])


def check_drawn(s, traj):
    j, prey, pred = expected_at(traj, s["t"])
    assert s["frame"] == j
    assert np.abs(np.array(s["prey"]) - prey).max() <= TOL
    assert np.abs(np.array(s["predators"]) - pred).max() <= TOL
    assert s["states"] == traj["pred_state"][j].tolist()
    alive, esc = traj["prey_alive"][j], traj["prey_escaped"][j]
    assert (s["alive"], s["killed"], s["escaped"]) == \
        (int((alive & ~esc).sum()), int((~alive).sum()), int((alive & esc).sum()))


def pixels(img, hex_colour, tol=3):
    """Number of pixels of (nearly) that colour: fills, not antialiased edges."""
    rgb = np.array([int(hex_colour[i:i + 2], 16) for i in (1, 3, 5)])
    return int((np.abs(img[..., :3].astype(int) - rgb).max(axis=-1) <= tol).sum())


# Six predator triangles fill some 330 pixels of their state's colour; antialiased
# edges of other strokes give a few dozen at most.
FILLED, ABSENT = 150, 40


def test_replay_in_chromium(page_env, run, capsys):
    page, log, path = page_env
    traj, summary = run
    assert path.stat().st_size < 5 * 2 ** 20

    # at load: the first step, as recorded
    s = state(page)
    assert s["t"] == 0 and s["frame"] == 0 and not s["playing"]
    check_drawn(s, traj)

    # play: time advances; what is drawn is the run at the time shown
    page.click("#play")
    page.wait_for_timeout(300)
    t0, d0 = page.evaluate("[performance.now(), window.baitball.state().draws]")
    page.wait_for_timeout(2000)
    t1, d1 = page.evaluate("[performance.now(), window.baitball.state().draws]")
    s = state(page)
    assert s["playing"] and s["t"] > 0.5
    fps = (d1 - d0) / ((t1 - t0) / 1000)
    with capsys.disabled():
        print(f"\n[replay] frame rate while playing in headless Chromium: {fps:.1f} fps")
    page.click("#play")                       # pause
    paused = state(page)
    assert not paused["playing"]
    check_drawn(paused, traj)                 # an in-between time: interpolated positions
    page.wait_for_timeout(300)
    assert state(page)["t"] == paused["t"]

    # scrub to the end: the counts of summary.json
    page.focus("#scrub")
    page.keyboard.press("End")
    s = state(page)
    assert s["frame"] == summary["steps"] and s["t"] == pytest.approx(summary["t_end"])
    assert (s["alive"], s["killed"], s["escaped"]) == \
        (summary["alive"], summary["killed"], summary["escaped"])
    check_drawn(s, traj)
    assert page.inner_text("#counts").split() == \
        ["alive", str(summary["alive"]), "killed", str(summary["killed"]),
         "escaped", str(summary["escaped"])]

    # the end frame drawn: predators home in RETURN grey, escaped prey (if any) as purple
    # rings
    shot = np.asarray(Image.open(io.BytesIO(page.locator("#view").screenshot())).convert("RGB"))
    assert len(np.unique(shot.reshape(-1, 3), axis=0)) > 20           # not blank
    assert pixels(shot, STATE_COLORS[4]) > FILLED
    assert (pixels(shot, ESCAPE_COLOR) > ABSENT) == (summary["escaped"] > 0)
    assert all(pixels(shot, c) < ABSENT for c in STATE_COLORS[:4])

    # single steps and scrubbing by keys
    page.keyboard.press("Home")
    for _ in range(3):
        page.click("#fwd")
    assert state(page)["frame"] == 3
    page.click("#back")
    s = state(page)
    assert s["frame"] == 2 and s["t"] == pytest.approx(traj["t"][2])
    check_drawn(s, traj)

    # a moment of the hunt: every predator in S1 (the ring closed), drawn in S1 green
    ring = int(np.nonzero((traj["pred_state"] == 1).all(axis=1))[0][0])
    page.focus("#scrub")
    page.keyboard.press("Home")
    for _ in range(ring):
        page.keyboard.press("ArrowRight")
    s = state(page)
    assert s["frame"] == ring and set(s["states"]) == {1}
    check_drawn(s, traj)
    shot = np.asarray(Image.open(io.BytesIO(page.locator("#view").screenshot())).convert("RGB"))
    assert pixels(shot, STATE_COLORS[1]) > FILLED
    assert all(pixels(shot, c) < ABSENT for k, c in enumerate(STATE_COLORS) if k != 1)

    # speed and the five toggles
    page.select_option("#speed", "8")
    assert state(page)["speed"] == 8
    before = state(page)["toggles"]
    assert before == {"trails": True, "links": False, "estimates": True, "orbit": True,
                      "sight": False}
    for name in before:
        page.click(f"#{name}")
    assert state(page)["toggles"] == {k: not v for k, v in before.items()}
    page.wait_for_timeout(100)
    assert state(page)["frame"] == ring       # toggling redraws the same moment

    # play from the end restarts; the space bar pauses
    page.focus("#scrub")
    page.keyboard.press("End")
    page.click("#play")
    page.wait_for_timeout(200)
    s = state(page)
    assert s["playing"] and s["t"] < summary["t_end"]
    page.evaluate("document.activeElement.blur()")
    page.keyboard.press("Space")
    assert not state(page)["playing"]
    page.keyboard.press("ArrowRight")          # a step forward pauses on the next step
    s = state(page)
    assert not s["playing"] and s["t"] == pytest.approx(traj["t"][s["frame"]])

    # nothing but the page itself was loaded, and nothing went wrong
    assert log["requests"] == [path.as_uri()], log["requests"]
    assert log["errors"] == []


# -- links and sight lines, and the obstacles that cut them ------------------------------

def seek(page, j):
    """Show step ``j`` through the time bar, as dragging it does."""
    page.evaluate("j => { const s = document.getElementById('scrub'); s.value = String(j); "
                  "s.dispatchEvent(new Event('input')); }", j)
    s = state(page)
    assert s["frame"] == j
    return s


def cut_by(obs, a, b):
    """Is the segment a-b cut (shapely, independently of the page): a disc when it passes
    closer than the radius to the centre, a polygon when it meets the boundary."""
    from shapely.geometry import LineString, Point, Polygon
    from baitball.config import CircleObstacle
    seg = LineString([a, b])
    return any(Point(o.center).distance(seg) < o.radius if isinstance(o, CircleObstacle)
               else seg.intersects(Polygon(o.points).exterior) for o in obs)


def expected_links(pos, member, r, obs):
    """(seen, cut): the pairs a < b of members within r, split by :func:`cut_by`."""
    seen, cut = [], []
    for a in range(len(pos)):
        for b in range(a + 1, len(pos)):
            if member[a] and member[b] and np.hypot(*np.subtract(pos[a], pos[b])) <= r:
                (cut if cut_by(obs, pos[a], pos[b]) else seen).append((a, b))
    return seen, cut


def prey_network(traj, j):
    """The prey network's members at step j: those in the arena while any is, then the
    survivors (the kernel's rule)."""
    alive, esc = traj["prey_alive"][j], traj["prey_escaped"][j]
    active = alive & ~esc
    return active if active.any() else alive


def test_sight_lines_join_each_predator_to_its_target(page_env, run):
    page, log, _ = page_env
    traj, _ = run
    target = traj["pred_target"]
    page.evaluate("document.activeElement.blur()")
    if state(page)["toggles"]["sight"]:
        page.click("#sight")
    assert state(page)["sight"] is None            # off: nothing drawn
    page.keyboard.press("s")                        # the key turns them on
    assert state(page)["toggles"]["sight"]
    frames = np.flatnonzero((target >= 0).any(axis=1))
    assert frames.size
    for j in frames[:: max(1, frames.size // 12)]:
        s = seek(page, int(j))
        want = [[l, int(k), False] for l, k in enumerate(target[j]) if k >= 0]
        assert s["sight"] == want, j             # no obstacle: none is cut
    page.keyboard.press("s")
    assert state(page)["sight"] is None and not state(page)["toggles"]["sight"]
    assert log["errors"] == []


@pytest.fixture(scope="module")
def obstacle_page_env(browser, obstacle_run_dir, tmp_path_factory):
    page, log, out = open_replay(browser, obstacle_run_dir, tmp_path_factory)
    yield page, log, out
    page.close()


@pytest.fixture(scope="module")
def obstacle_run(obstacle_run_dir):
    from baitball.viz.rundata import load_run
    from baitball.world import obstacles
    run = load_run(obstacle_run_dir)
    return run, obstacles(run.config)


def test_links_hidden_by_an_obstacle_are_not_drawn(obstacle_page_env, obstacle_run):
    from baitball.viz.style import OBSTACLE_COLOR
    page, log, path = obstacle_page_env
    run, obs = obstacle_run
    traj, cfg = run.trajectory, run.config
    meta = page.evaluate("({n: window.baitball.meta.obstacles, "
                         "occ: window.baitball.meta.occlusion})")
    assert meta == {"n": len(obs), "occ": True} and len(obs) == 7
    assert (obs[0].center, obs[0].radius) == ((-6.8, -7.2), 0.3)   # tests/conftest.py

    # off by default; the obstacles are drawn
    s = seek(page, 0)
    assert s["links"] is None and s["sight"] is None
    assert not s["toggles"]["links"] and not s["toggles"]["sight"]
    off = np.asarray(Image.open(io.BytesIO(page.locator("#view").screenshot())).convert("RGB"))
    assert pixels(off, OBSTACLE_COLOR) > 7 * 500
    page.evaluate("document.activeElement.blur()")
    page.keyboard.press("l")
    s = state(page)
    assert s["toggles"]["links"] and s["links"] is not None
    on = np.asarray(Image.open(io.BytesIO(page.locator("#view").screenshot())).convert("RGB"))
    assert (np.abs(on.astype(int) - off).max(axis=-1) > 30).sum() > 300   # lines appeared

    # step 0: prey 0 and 1 are 0.8 m apart, within r_c, and the disc between them cuts
    # their link (and those along the row behind it)
    prey = np.array(s["prey"])
    assert np.hypot(*(prey[0] - prey[1])) == pytest.approx(0.8)
    assert 0.8 < cfg.prey.r_c
    seen, cut = expected_links(traj["prey_pos"][0], prey_network(traj, 0), cfg.prey.r_c, obs)
    assert (0, 1) in cut and (0, 1) not in map(tuple, s["links"]["prey"])
    assert s["links"]["prey_hidden"] == len(cut) >= 1

    # every step: the links drawn are the pairs within range (at the recorded positions)
    # that no obstacle hides, and the sight lines join each predator to its target, cut
    # where shapely says
    page.click("#sight")
    n_sight = 0
    for j in range(len(traj["t"])):
        s = seek(page, j)
        prey_j, pred_j = traj["prey_pos"][j], traj["pred_pos"][j]
        for group, pos, member, r in (
                ("prey", prey_j, prey_network(traj, j), cfg.prey.r_c),
                ("predators", pred_j, [True] * len(pred_j), cfg.predators.r_comm)):
            seen, cut = expected_links(pos, member, r, obs)
            assert [tuple(p) for p in s["links"][group]] == seen, (j, group)
            assert s["links"][f"{group}_hidden"] == len(cut), (j, group)
        want = [[l, int(k), cut_by(obs, prey_j[k], pred_j[l])]
                for l, k in enumerate(traj["pred_target"][j]) if k >= 0]
        assert s["sight"] == want, j
        n_sight += len(want)
    assert n_sight == int((traj["pred_target"] >= 0).sum()) > 0
    assert log["requests"] == [path.as_uri()] and log["errors"] == []


def test_a_moving_food_moves_on_the_page(browser, obstacle_run, tmp_path):
    # a food_pos recorded by the run (here written into the trajectory by hand)
    from dataclasses import replace
    from baitball.viz.replay import write_replay
    run, _ = obstacle_run
    tr = dict(run.trajectory)
    T = len(tr["t"])
    tr["food_pos"] = np.array([6.0, 6.0]) + np.outer(np.linspace(0.0, 1.0, T), [-3.0, 1.0])
    write_replay(replace(run, trajectory=tr), tmp_path / "replay.html")
    page, log, _ = open_page(browser, tmp_path / "replay.html")
    for j in (0, T // 3, T - 1):
        s = seek(page, j)
        assert np.abs(np.array(s["food"]) - tr["food_pos"][j]).max() <= TOL, j
    # between two steps the star is interpolated like the vehicles; a pause can land on a
    # step's time on a busy machine (one frame drawn in a step's span), so play on then
    t = tr["t"]
    for _ in range(5):
        page.click("#play")
        page.wait_for_function(f"window.baitball.state().t > {state(page)['t'] + 0.3}")
        page.click("#play")
        s = state(page)
        assert not s["playing"], s["t"]
        if not np.isclose(s["t"], t).any():
            break
    assert not np.isclose(s["t"], t).any(), s["t"]
    want = [np.interp(s["t"], t, tr["food_pos"][:, c]) for c in (0, 1)]
    assert np.abs(np.array(s["food"]) - want).max() <= TOL
    assert log["errors"] == []
    page.close()
