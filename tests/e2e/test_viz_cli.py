"""``baitball plot``, ``animate``, ``view``, ``track --controller all`` and the progress
bar, run as a user types them, on one paper run shared by the session."""

import json
import os
import pty
import shutil
import subprocess
import sys

import numpy as np
import pytest
from PIL import Image, ImageSequence

from baitball.tracking_case import KEYS, reference_circle


def bb(*args, env=None, stderr=subprocess.PIPE):
    return subprocess.run([sys.executable, "-m", "baitball.cli", *args], stdout=subprocess.PIPE,
                          stderr=stderr, text=True, env=env)


@pytest.fixture(scope="session")
def paper_dir(paper_run_dir):
    # tests/conftest.py: the session simulates the paper once, for tests/viz too
    return paper_run_dir


@pytest.fixture
def run_copy(paper_dir, tmp_path):
    """The paper run's three data files in a fresh folder (no figures yet)."""
    d = tmp_path / "run"
    d.mkdir()
    for name in ("trajectory.npz", "summary.json", "config.yaml"):
        shutil.copy(paper_dir / name, d / name)
    return d


def summary(d):
    return json.loads((d / "summary.json").read_text())


def one_line_error(r, needle):
    lines = r.stderr.strip().splitlines()
    assert r.returncode == 2, (r.returncode, r.stderr)
    assert len(lines) == 1 and needle in lines[0] and "Traceback" not in r.stderr, r.stderr


# -- plot -------------------------------------------------------------------------------

def test_plot_writes_every_figure_in_the_formats_asked(run_copy):
    r = bb("plot", str(run_copy), "--format", "pdf", "--quiet")
    assert r.returncode == 0, r.stderr
    names = sorted(p.name for p in (run_copy / "figures").iterdir()
                   if p.name != ".baitball.json")  # the marker of a directory plot wrote
    stems = ("frames", "survival", "states", "estimation", "tracking_error", "state_diagram")
    assert names == sorted(f"{s}.pdf" for s in stems)
    assert (run_copy / "figures" / "survival.pdf").read_bytes().startswith(b"%PDF")
    assert r.stderr == ""       # stderr is a pipe: no progress bar


@pytest.mark.parametrize("args, needle", [
    (["nowhere"], "nowhere"),
    (["{empty}"], "trajectory.npz"),
])
def test_plot_bad_input_is_one_line(run_copy, tmp_path, args, needle):
    (tmp_path / "empty").mkdir()
    args = [a.format(empty=tmp_path / "empty", run=run_copy) for a in args]
    one_line_error(bb("plot", *args), needle)
    assert not (tmp_path / "empty" / "figures").exists()


# -- animate ----------------------------------------------------------------------------

def test_animate_gif_has_duration_times_fps_frames(paper_dir, tmp_path):
    out = tmp_path / "hunt.gif"
    r = bb("animate", str(paper_dir), "--fps", "5", "--speed", "10", "--size", "320",
           "--out", str(out))
    assert r.returncode == 0, r.stderr
    duration = summary(paper_dir)["t_end"] / 10
    with Image.open(out) as im:
        assert im.size == (320, 320)
        frames = list(ImageSequence.Iterator(im))
        assert len(frames) == round(duration * 5)
        assert all(f.info["duration"] == 200 for f in frames)
    assert f"{len(frames)} frames" in r.stdout


def test_animate_mp4_has_duration_times_fps_frames(paper_dir, tmp_path):
    import imageio_ffmpeg
    from baitball.viz.animation import Renderer
    from baitball.viz.rundata import load_run
    out = tmp_path / "hunt.mp4"
    r = bb("animate", str(paper_dir), "--format", "mp4", "--fps", "4", "--speed", "8",
           "--size", "320", "--out", str(out), "--quiet")
    assert r.returncode == 0, r.stderr
    gen = imageio_ffmpeg.read_frames(str(out))
    meta = next(gen)
    frames = [np.frombuffer(f, np.uint8).reshape(320, 320, 3) for f in gen]
    duration = summary(paper_dir)["t_end"] / 8
    assert meta["fps"] == 4 and meta["size"] == (320, 320) and meta["codec"] == "h264"
    assert len(frames) == round(duration * 4)
    # the decoded first frame is the rendered start, up to H.264 and yuv420p losses
    run = load_run(paper_dir)
    s = run.summary
    ref = Renderer(run.trajectory, r2=run.config.predators.r2, size=320,
                   title=f"seed {s['seed']}: {s['mode']}, {s['controller']}").render(0.0)
    ref = ref.astype(int)
    assert np.abs(frames[0].astype(int) - ref).mean() < 6.0


@pytest.mark.parametrize("args, needle", [
    (["--fps", "60"], "--fps"),
    (["--format", "gif", "--out", "{tmp}/a.mp4"], "suffix"),
    (["--start", "9999"], "--start"),
    (["--out", "{tmp}/no/such/dir/a.gif"], "not a directory"),
])
def test_animate_bad_input_is_one_line(paper_dir, tmp_path, args, needle):
    args = [a.format(tmp=tmp_path) for a in args]
    one_line_error(bb("animate", str(paper_dir), *args), needle)
    assert not list(tmp_path.iterdir())


# -- view -------------------------------------------------------------------------------

def test_view_writes_a_small_page_and_opens_it(paper_dir, tmp_path):
    # --open goes through Python's webbrowser, which honours $BROWSER: a script that
    # records the URL it is given stands in for the user's browser.
    seen = tmp_path / "opened.txt"
    browser = tmp_path / "browser.sh"
    browser.write_text(f'#!/bin/sh\nprintf "%s" "$1" > "{seen}"\n')
    browser.chmod(0o755)
    env = dict(os.environ, BROWSER=f"{browser} %s")
    out = tmp_path / "replay.html"
    r = bb("view", str(paper_dir), "--out", str(out), "--open", env=env)
    assert r.returncode == 0, r.stderr
    assert out.stat().st_size < 5 * 2 ** 20
    assert seen.read_text() == out.resolve().as_uri()


def test_view_default_path_and_bad_dir(run_copy, tmp_path):
    r = bb("view", str(run_copy))
    assert r.returncode == 0, r.stderr
    assert (run_copy / "replay.html").is_file() and "replay.html" in r.stdout
    (run_copy / "summary.json").unlink()
    one_line_error(bb("view", str(run_copy)), "summary.json")


# -- a run with obstacles: drawn in the frames, the figures, the GIF and the page ---------

def obstacle_pixels(img, tol=8):
    """Pixels of (nearly) the obstacles' fill colour."""
    from baitball.viz.style import OBSTACLE_COLOR
    rgb = np.array([int(OBSTACLE_COLOR[i:i + 2], 16) for i in (1, 3, 5)])
    return int((np.abs(np.asarray(img.convert("RGB")).astype(int) - rgb).max(axis=-1)
                <= tol).sum())


def test_a_run_with_obstacles_draws_them_everywhere(obstacle_run_dir, paper_dir, tmp_path):
    import re
    from baitball.viz.rundata import load_run
    from baitball.world import obstacles
    obs = obstacles(load_run(obstacle_run_dir).config)
    assert len(obs) == 7
    # baitball run wrote the frames with the obstacles in each of the eight (some 1000
    # pixels a frame at 110 dpi); the paper run, without obstacles, has none of the colour
    with Image.open(obstacle_run_dir / "frames.png") as im:
        assert obstacle_pixels(im) > 8 * 1000
    with Image.open(paper_dir / "frames.png") as im:
        assert obstacle_pixels(im) < 40
    names = sorted(p.name for p in (obstacle_run_dir / "figures").iterdir())
    assert names == sorted(f"{s}.{f}" for s in ("frames", "survival", "states", "estimation",
                                                "state_diagram") for f in ("png", "svg"))
    # plot, animate and view on a copy of the data
    d = tmp_path / "run"
    d.mkdir()
    for name in ("trajectory.npz", "summary.json", "config.yaml"):
        shutil.copy(obstacle_run_dir / name, d / name)
    r = bb("plot", str(d), "--format", "png", "--quiet")
    assert r.returncode == 0, r.stderr
    with Image.open(d / "figures" / "frames.png") as im:
        assert obstacle_pixels(im) > 8 * 1000
    r = bb("animate", str(d), "--fps", "4", "--speed", "2", "--size", "320", "--quiet")
    assert r.returncode == 0, r.stderr
    with Image.open(d / "hunt.gif") as im:
        frames = [f.convert("RGB") for f in ImageSequence.Iterator(im)]
    assert len(frames) == round(5.0 / 2 * 4)
    assert all(obstacle_pixels(f) > 1000 for f in frames)      # in every frame
    r = bb("view", str(d))
    assert r.returncode == 0, r.stderr
    html = (d / "replay.html").read_text()
    data = json.loads(re.search(r'<script id="bb-data" type="application/json">(.*?)'
                                r'</script>', html, re.S).group(1))
    assert len(data["obstacles"]["discs"]) + len(data["obstacles"]["polygons"]) == len(obs)


# -- track: Fig. 2 for each controller side by side --------------------------------------

def test_track_all_draws_fig2_per_controller(tmp_path):
    from baitball.commands.track import plot_track_dir
    r = bb("track", "--controller", "all", "--dt", "0.02", "--out", str(tmp_path))
    assert r.returncode == 0, r.stderr
    names = ("paper", "kanayama", "jiang-nijmeijer")
    for name in names:
        assert (tmp_path / f"tracking-{name}.csv").is_file()
    assert (tmp_path / "tracking.png").is_file()
    r = bb("plot", str(tmp_path), "--format", "svg")
    assert r.returncode == 0, r.stderr
    assert (tmp_path / "figures" / "tracking.svg").is_file()
    _, drawn = plot_track_dir(tmp_path, ("png",))
    assert list(drawn) == list(names)          # side by side, in this order
    for name in names:
        table = np.loadtxt(tmp_path / f"tracking-{name}.csv", delimiter=",", skiprows=1)
        col = {k: table[:, i] for i, k in enumerate(KEYS)}
        t, x_e = drawn[name]["x_e"]
        np.testing.assert_array_equal(x_e, col["x_e"])
        # the reference drawn is the paper's circle of radius v_d / omega_d = 1
        x_r, y_r, _ = reference_circle(t, 0.5, 0.5)
        np.testing.assert_allclose(drawn[name]["reference"][0], x_r, atol=1e-9)
        np.testing.assert_allclose(drawn[name]["reference"][1], y_r, atol=1e-9)
        # each law converges (paper Fig. 2a): errors vanish by the end
        for k in ("x_e", "y_e", "theta_e"):
            assert abs(drawn[name][k][1][-1]) < 1e-3, (name, k)


# -- run: --no-plots, --quiet and the progress bar ---------------------------------------

def run_on_a_terminal(*args):
    """Run ``baitball`` with stderr on a pseudo-terminal; returns (code, stderr text)."""
    master, slave = pty.openpty()
    env = dict(os.environ, BAITBALL_PROGRESS_DELAY="0")
    proc = subprocess.Popen([sys.executable, "-m", "baitball.cli", *args],
                            stdout=subprocess.DEVNULL, stderr=slave, env=env)
    os.close(slave)
    chunks = []
    while True:
        try:
            data = os.read(master, 4096)
        except OSError:       # EIO: the terminal's other end is closed
            break
        if not data:
            break
        chunks.append(data)
    os.close(master)
    return proc.wait(), b"".join(chunks).decode(errors="replace")


SHORT = ("--set", "sim.t_max=3")


def test_run_shows_a_progress_bar_on_a_terminal_and_no_plots(tmp_path):
    code, err = run_on_a_terminal("run", *SHORT, "--no-plots", "--out", str(tmp_path / "a"))
    assert code == 0, err
    assert "run [" in err and "100%" in err
    assert not (tmp_path / "a" / "figures").exists()
    assert not (tmp_path / "a" / "frames.png").exists()
    assert (tmp_path / "a" / "trajectory.npz").is_file()


def test_quiet_silences_the_bar_and_a_pipe_gets_none(tmp_path):
    code, err = run_on_a_terminal("run", *SHORT, "--no-plots", "--quiet",
                                  "--out", str(tmp_path / "b"))
    assert code == 0 and err == ""
    env = dict(os.environ, BAITBALL_PROGRESS_DELAY="0")
    r = bb("run", *SHORT, "--no-plots", "--out", str(tmp_path / "c"), env=env)
    assert r.returncode == 0 and r.stderr == ""
