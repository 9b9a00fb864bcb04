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
def paper_dir(tmp_path_factory):
    # The same folder as tests/viz/conftest.py: the session simulates the paper once.
    d = tmp_path_factory.getbasetemp() / "viz-paper-run"
    if not (d / "frames.png").is_file():      # frames.png is written last
        r = subprocess.run([sys.executable, "-m", "baitball.cli", "run", "--seed", "0",
                            "--out", str(d)], capture_output=True, text=True)
        assert r.returncode == 0, r.stderr
    return d


@pytest.fixture(scope="module")
def page_env(paper_dir, tmp_path_factory):
    from playwright.sync_api import sync_playwright
    out = tmp_path_factory.mktemp("replay") / "replay.html"
    r = subprocess.run([sys.executable, "-m", "baitball.cli", "view", str(paper_dir),
                        "--out", str(out)], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    profile = tmp_path_factory.mktemp("chromium-profile")   # a fresh user-data-dir
    with sync_playwright() as p:
        ctx = p.chromium.launch_persistent_context(
            str(profile), executable_path=chromium_path(), headless=True,
            args=CHROMIUM_ARGS, viewport={"width": 1100, "height": 780})
        page = ctx.new_page()
        log = {"errors": [], "requests": []}
        page.on("console", lambda m: m.type == "error" and log["errors"].append(m.text))
        page.on("pageerror", lambda e: log["errors"].append(str(e)))
        page.on("request", lambda q: log["requests"].append(q.url))
        page.goto(out.as_uri())
        page.wait_for_function("window.baitball !== undefined")
        yield page, log, out
        ctx.close()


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

    # speed and the four toggles
    page.select_option("#speed", "8")
    assert state(page)["speed"] == 8
    before = state(page)["toggles"]
    assert before == {"trails": True, "links": False, "estimates": True, "orbit": True}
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
