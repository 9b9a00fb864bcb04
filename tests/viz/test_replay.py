"""The replay page: self-contained, small, and carrying the run's data faithfully.

The page is also driven in a real Chromium by tests/e2e/test_viz_browser.py.
"""

import base64
import json
import re
from dataclasses import replace

import numpy as np
import pytest

from baitball.viz.replay import POSITION_SCALE, _pack, replay_data, replay_html, write_replay
from baitball.viz.rundata import RunData


def unpack(d):
    """Decode an embedded array as the page does (little-endian integers / scale)."""
    raw = np.frombuffer(base64.b64decode(d["b64"]), dtype="<" + d["dtype"]).astype(float)
    if "nan" in d:
        raw[raw == d["nan"]] = np.nan
    return (raw / d["scale"]).reshape(d["shape"])


def embedded(html):
    m = re.search(r'<script id="bb-data" type="application/json">(.*?)</script>', html, re.S)
    return json.loads(m.group(1))


def test_pack_round_trips_within_half_a_centimetre():
    rng = np.random.default_rng(0)
    a = rng.uniform(-12, 12, (50, 7, 2))
    a[3, 2, 1] = np.nan
    d = _pack(a, POSITION_SCALE)
    assert d["dtype"] == "i2"
    b = unpack(d)
    assert np.isnan(b[3, 2, 1])
    ok = ~np.isnan(a)
    assert np.abs(b[ok] - a[ok]).max() <= 0.5 / POSITION_SCALE + 1e-12


def test_pack_widens_when_positions_leave_int16():
    a = np.array([[400.0, -1.0]])      # 40000 cm does not fit in int16
    d = _pack(a, POSITION_SCALE)
    assert d["dtype"] == "i4"
    np.testing.assert_allclose(unpack(d), a)


def test_page_is_self_contained_and_small(paper):
    html = replay_html(paper)
    size = len(html.encode())
    assert size < 5 * 2 ** 20, size
    # no external resource of any kind: no URL scheme, no src/href attributes
    assert not re.search(r"https?:|//cdn|\bsrc\s*=|\bhref\s*=|@import|url\(", html)
    assert html.count("<script") == 2      # the data and the code, both inline


def test_embedded_data_is_the_run(paper):
    d = embedded(replay_html(paper))
    tr, s = paper.trajectory, paper.summary
    np.testing.assert_allclose(d["t"], tr["t"], atol=1e-6)
    for key in ("prey_pos", "pred_pos", "pred_cog_est", "prey_food_est"):
        np.testing.assert_allclose(unpack(d["arrays"][key]), tr[key], atol=0.005 + 1e-9)
    assert (unpack(d["arrays"]["pred_state"]) == tr["pred_state"]).all()
    status = unpack(d["arrays"]["prey_status"])
    assert (status == 2).sum(axis=1).tolist() == (~tr["prey_alive"]).sum(axis=1).tolist()
    assert (status[-1] == 1).sum() == s["escaped"] and (status[-1] == 0).sum() == s["alive"]
    assert d["r2"] == paper.config.predators.r2 and d["r_c"] == paper.config.prey.r_c
    assert d["summary"]["killed"] == s["killed"]


def test_a_full_length_run_stays_under_5_mb(paper):
    # A paper run lasting the whole t_max = 300 s: 3001 frames (the worst case).
    tr = paper.trajectory
    T = 3001
    idx = np.minimum(np.arange(T), len(tr["t"]) - 1)
    long = {k: (v[idx] if isinstance(v, np.ndarray) and v.ndim and len(v) == len(tr["t"])
                else v) for k, v in tr.items()}
    long["t"] = 0.1 * np.arange(T)
    size = len(replay_html(replace(paper, trajectory=long)).encode())
    assert size < 5 * 2 ** 20, size


def test_script_end_in_a_title_cannot_break_out(paper):
    evil = dict(paper.summary, seed="</script><script>alert(1)</script>")
    html = replay_html(RunData(paper.path, paper.trajectory, evil, paper.config))
    assert html.count("</script>") == 2
    assert embedded(html)["title"].endswith("</script><script>alert(1)</script>")


def test_write_replay_is_atomic_and_reports_its_size(paper, tmp_path):
    info = write_replay(paper, tmp_path / "replay.html")
    assert info["bytes"] == (tmp_path / "replay.html").stat().st_size
    assert [p.name for p in tmp_path.iterdir()] == ["replay.html"]   # no temp file left


def test_colours_are_the_figures(paper):
    from baitball.viz.style import STATE_COLORS
    assert replay_data(paper)["colors"]["states"] == list(STATE_COLORS)


@pytest.mark.parametrize("missing", ["trajectory.npz", "summary.json", "config.yaml"])
def test_load_run_names_the_missing_file(paper_dir, tmp_path, missing):
    import shutil
    from baitball.viz.rundata import RunDataError, load_run
    for name in ("trajectory.npz", "summary.json", "config.yaml"):
        if name != missing:
            shutil.copy(paper_dir / name, tmp_path / name)
    with pytest.raises(RunDataError, match=missing):
        load_run(tmp_path)


def test_load_run_rejects_damaged_files(paper_dir, tmp_path):
    import shutil
    import zipfile
    from baitball.viz.rundata import RunDataError, load_run
    for name in ("trajectory.npz", "summary.json", "config.yaml"):
        shutil.copy(paper_dir / name, tmp_path / name)
    good = (tmp_path / "trajectory.npz").read_bytes()
    (tmp_path / "trajectory.npz").write_bytes(b"PK\x03\x04 not really a zip")
    with pytest.raises(RunDataError, match="trajectory.npz: not an .npz archive"):
        load_run(tmp_path)
    with zipfile.ZipFile(tmp_path / "trajectory.npz", "w") as zf:
        zf.writestr("t.npy", b"not an array")
    with pytest.raises(RunDataError, match="trajectory.npz: t: not a readable array"):
        load_run(tmp_path)
    (tmp_path / "trajectory.npz").write_bytes(good)
    (tmp_path / "summary.json").write_text("[1")
    with pytest.raises(RunDataError, match="summary.json: not readable JSON"):
        load_run(tmp_path)
    shutil.copy(paper_dir / "summary.json", tmp_path / "summary.json")
    (tmp_path / "config.yaml").write_text("sim: {dt: -1}\n")
    with pytest.raises(RunDataError, match="config.yaml: sim.dt"):
        load_run(tmp_path)


@pytest.mark.parametrize("evil", [
    "<!--<script>", "<!-- </script> -->", "</SCRIPT >", "\u2028\u2029", "&lt;&", "]]>",
    "<script>x()</script><!--",
])
def test_no_summary_string_can_end_or_swallow_the_pages_script(paper, evil):
    # "<!--<script>" puts an HTML parser in the script's double-escaped state, where the
    # data block's "</script>" no longer ends it and the page's own script is swallowed
    s = dict(paper.summary, mode=evil, controller=evil + "x")
    html = replay_html(RunData(paper.path, paper.trajectory, s, paper.config))
    assert html.count("</script>") == 2 and html.lower().count("<script") == 2
    m = re.search(r'<script id="bb-data" type="application/json">(.*?)</script>', html, re.S)
    block = m.group(1)
    assert "<" not in block and ">" not in block and "&" not in block
    assert "\u2028" not in block and "\u2029" not in block
    d = json.loads(block)
    assert d["summary"]["mode"] == evil and d["summary"]["controller"] == evil + "x"
    # the page's own script is the one after the data block, whole
    assert "window.baitball" in html[m.end():]
