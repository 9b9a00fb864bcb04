"""Animation: frame times, interpolation, what each frame draws, and the encoders."""

import numpy as np
import pytest
from matplotlib.colors import to_rgba
from PIL import Image, ImageSequence

from baitball.viz.animation import Renderer, _write_gif, animate, frame_times, sample
from baitball.viz.style import STATE_COLORS


@pytest.mark.parametrize("start, end, fps, speed", [(0, 52.2, 10, 4), (0, 52.2, 5, 10),
                                                    (3, 9, 24, 1), (0, 0.05, 10, 1)])
def test_frame_times_are_duration_times_fps(start, end, fps, speed):
    times = frame_times(start, end, fps, speed)
    n = max(1, round((end - start) / speed * fps))
    assert len(times) == n
    assert times[0] == start
    if n > 1:
        assert times[-1] == pytest.approx(end)
        assert np.diff(times) == pytest.approx(np.full(n - 1, (end - start) / (n - 1)))


def test_sample_interpolates_positions_and_holds_discrete_state(tiny):
    tr = tiny          # prey k at x = k + 0.1 t, linear: exact under lerp
    for tau in (0.0, 0.2, 1.25, 1.5, 2.49, 2.5):
        s = sample(tr, tau)
        np.testing.assert_allclose(s["prey_pos"][:, 0], np.arange(3) + 0.1 * tau, atol=1e-12)
        j = int(np.floor(tau / 0.5 + 1e-9))
        assert s["frame"] == min(j, 5)
        assert (s["state"] == tr["pred_state"][s["frame"]]).all()
        assert (s["alive"] == tr["prey_alive"][s["frame"]]).all()
    assert sample(tr, 99.0)["frame"] == 5


def test_each_frame_draws_the_sampled_run(tiny):
    tr = tiny
    r = Renderer(tr, r2=2.5, size=200)
    assert r.size == 208                      # rounded up to a multiple of 16
    s = r.draw(2.0)                           # frame 4: prey 0 killed, prey 2 escaped
    np.testing.assert_allclose(r.prey.get_offsets(), s["prey_pos"][[1]])
    np.testing.assert_allclose(r.escaped.get_offsets(), s["prey_pos"][[2]])
    np.testing.assert_allclose(r.killed.get_offsets(), s["prey_pos"][[0]])
    np.testing.assert_allclose(r.pred.get_offsets(), s["pred_pos"])
    np.testing.assert_allclose(r.pred.get_facecolor(),
                               [to_rgba(STATE_COLORS[k]) for k in tr["pred_state"][4]])
    assert "killed  1" in r.clock.get_text() and "escaped  1" in r.clock.get_text()
    assert r.orbit.get_visible()
    r.draw(2.5)                               # all RETURN: no orbit, no estimates
    assert not r.orbit.get_visible() and len(r.cog.get_offsets()) == 0
    img = r.render(1.0)
    assert img.shape == (208, 208, 3) and img.dtype == np.uint8


def test_gif_keeps_identical_frames(tmp_path):
    # Pillow merges identical consecutive frames; the writer must keep one per time.
    rng = np.random.default_rng(1)
    a = rng.integers(0, 255, (32, 32, 3), dtype=np.uint8)
    b = 255 - a
    frames = [a, a, a, b, b, a]

    path = tmp_path / "x.gif"
    assert _write_gif(iter(frames), path, fps=10) == 6
    with Image.open(path) as im:
        assert sum(1 for _ in ImageSequence.Iterator(im)) == 6


def test_small_gif_decodes_to_its_frames(tiny, tmp_path):
    tr = tiny
    path = tmp_path / "tiny.gif"
    info = animate(tr, path, "gif", fps=4, speed=1.0, size=160, r2=2.5)
    assert info["frames"] == round(2.5 / 1.0 * 4) == 10
    with Image.open(path) as im:
        frames = [f.convert("RGB") for f in ImageSequence.Iterator(im)]
        assert im.info["duration"] == 250 and im.info["loop"] == 0
    assert len(frames) == 10
    # the first decoded frame is the rendered t = 0 image up to the 256-colour palette
    ref = Renderer(tr, r2=2.5, size=160).render(0.0).astype(int)
    diff = np.abs(np.asarray(frames[0]).astype(int) - ref)
    assert diff.mean() < 3.0


def test_bad_format_and_empty_window(tiny):
    tr = tiny
    with pytest.raises(ValueError, match="format"):
        animate(tr, "x.avi", "avi")
    with pytest.raises(ValueError, match="empty time window"):
        animate(tr, "x.gif", "gif", start=2.0, end=1.0)
