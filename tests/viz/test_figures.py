"""The figures' data against the run they draw: summary.json and the trajectory.

Each plot function returns what it drew; these tests check those numbers against
summary.json (written by the metrics monitor, a separate code path), against values
recomputed here from the raw trajectory, and against a hand-made trajectory whose
answers are known in closed form. Pixels are not compared.
"""

import xml.etree.ElementTree as ET

import numpy as np
import pytest
from PIL import Image

from baitball.models.predators import STATE_NAMES, S0, S1, S3
from baitball.viz.figures import (FIGURES, estimation_data, plot_estimation, plot_states,
                                  plot_survival, plot_tracking_error, state_segments,
                                  survival_data, tracking_data, write_figures)
from baitball.metrics import RING_CLOSED_DEG, largest_gap_deg
from baitball.viz.frames import event_frames, plot_frames


# -- against the paper run ---------------------------------------------------------------

def test_survival_curve_ends_at_the_summary_and_steps_at_each_event(paper, tmp_path):
    tr, s = paper.trajectory, paper.summary
    d = plot_survival(tr, tmp_path / "survival", ("png",))
    assert (d["alive"][-1], d["killed"][-1], d["escaped"][-1]) == \
        (s["alive"], s["killed"], s["escaped"])
    assert (d["alive"] + d["killed"] + d["escaped"] == s["n_prey"]).all()
    # killed(t) counts the kill times up to t, escaped(t) the escape times (summary lists)
    t = d["t"]
    kills = np.array(s["kill_times"])
    escapes = np.array(s["escape_times"])
    assert (d["killed"] == (kills[None, :] <= t[:, None] + 1e-9).sum(axis=1)).all()
    assert (d["escaped"] == (escapes[None, :] <= t[:, None] + 1e-9).sum(axis=1)).all()
    assert d["killed"][0] == d["escaped"][0] == 0 and d["alive"][0] == s["n_prey"]


def test_state_timeline_adds_up_to_time_in_state_and_follows_the_transitions(paper, tmp_path):
    tr, s = paper.trajectory, paper.summary
    d = plot_states(tr, tmp_path / "states", ("png",))
    P = s["n_predators"]
    assert len(d["segments"]) == P
    total = np.zeros(len(STATE_NAMES))
    for segs in d["segments"]:
        # rows tile [0, t_end] without gap or overlap
        assert segs[0][0] == 0.0 and segs[-1][1] == pytest.approx(s["t_end"])
        assert all(a[1] == b[0] for a, b in zip(segs, segs[1:]))
        for a, b, st in segs:
            total[st] += b - a
    for k, name in enumerate(STATE_NAMES):
        assert total[k] == pytest.approx(s["time_in_state"][name], abs=1e-6), name
    # Each row's sequence of states is the summary's transition list for that predator.
    for l in range(P):
        seq = [int(d["initial"][l])] + [st for _, _, st in d["segments"][l]]
        changes = [(STATE_NAMES[a], STATE_NAMES[b]) for a, b in zip(seq, seq[1:]) if a != b]
        listed = [(old, new) for _, who, old, new in s["transitions"] if who == l]
        assert changes == listed, l
        # and each change starts a segment at the transition's time
        starts = {round(a, 6) for a, _, _ in d["segments"][l]}
        assert {round(t, 6) for t, who, _, _ in s["transitions"] if who == l} <= starts | {0.0}
    # kill marks: every kill of the summary, on its killer's row
    marked = sorted(t for row in d["kills"] for t in row)
    assert marked == pytest.approx(s["kill_times"])


def test_estimation_errors_recomputed_from_positions(paper, tmp_path):
    tr = paper.trajectory
    d = plot_estimation(tr, tmp_path / "estimation", ("png",))
    food = np.asarray(paper.config.food.position)
    alive = tr["prey_alive"]
    err_w = np.linalg.norm(tr["prey_food_est"] - food, axis=-1)
    food_ref = np.where(alive, err_w, 0).sum(1) / np.maximum(alive.sum(1), 1)
    np.testing.assert_allclose(d["food"], food_ref, rtol=1e-12, atol=1e-12)
    active = alive & ~tr["prey_escaped"]
    n = active.sum(1)
    cog = np.where(active[..., None], tr["prey_pos"], 0).sum(1) / np.maximum(n, 1)[:, None]
    cog_ref = np.linalg.norm(tr["pred_cog_est"] - cog[:, None], axis=-1).mean(1)
    cog_ref = np.where(n > 0, cog_ref, np.nan)
    np.testing.assert_allclose(d["cog"], cog_ref, rtol=1e-12, atol=1e-12)
    assert np.isnan(d["cog"][-1]) == (paper.summary["alive"] == 0)


def test_tracking_error_combines_to_the_summary_rms(paper, tmp_path):
    s = paper.summary
    assert s["mode"] == "unicycle"
    d = plot_tracking_error(paper.trajectory, tmp_path / "tracking", ("png",))
    for group, key in (("prey", "prey"), ("pred", "predators")):
        n = d[f"{group}_n"]
        for kind in ("position", "heading"):
            rms = np.nan_to_num(d[f"{group}_{kind}"])
            whole = np.sqrt((n * rms ** 2).sum() / n.sum())
            assert whole == pytest.approx(s["tracking_rms"][key][kind], rel=1e-9), (group, kind)


def test_event_frames_are_the_storys_beats(paper):
    tr, s = paper.trajectory, paper.summary
    picks = dict(event_frames(tr))
    t, st = tr["t"], tr["pred_state"]
    idx = [i for _, i in event_frames(tr)]
    assert idx == sorted(idx) and len(idx) == 8
    assert t[picks["end"]] == pytest.approx(s["t_end"])
    ring = picks["ring"]
    assert picks["chase"] == max(1, ring // 2)

    def closed(i):  # every predator encircling, no gap over 90 deg seen from the school
        play = tr["prey_alive"][i] & ~tr["prey_escaped"][i]
        return (st[i] == S1).all() and largest_gap_deg(
            tr["pred_pos"][i], tr["prey_pos"][i][play].mean(axis=0)) <= RING_CLOSED_DEG
    assert closed(ring) and not any(closed(i) for i in range(ring))
    attack, out = picks["first attack"], picks["break-out"]
    assert (st[attack] == S3).any() and not (st[:attack] == S3).any()
    # the break-out: the first attack's last frame
    assert all((st[i] == S3).any() for i in range(attack, out + 1))
    assert not (st[out + 1] == S3).any()
    # the chase again: within the first spell after it of the whole pod in S0
    again = picks["chase again"]
    chases = [i for i in range(out + 1, len(t)) if (st[i] == S0).all()]
    assert again >= chases[0] and all((st[i] == S0).all() for i in range(chases[0], again + 1))
    ring2 = picks["ring again"]
    assert closed(ring2) and not any(closed(i) for i in range(again + 1, ring2))
    assert t[picks["last kill"]] == pytest.approx(max(s["kill_times"]))


def test_the_run_wrote_every_figure(paper_dir, paper):
    figs = paper_dir / "figures"
    for stem in FIGURES:
        png, svg = figs / f"{stem}.png", figs / f"{stem}.svg"
        with Image.open(png) as im:
            assert im.format == "PNG" and min(im.size) > 200
        assert ET.parse(svg).getroot().tag.endswith("svg")
    # frames.png at the top of the run directory, as before: the same figure
    assert (paper_dir / "frames.png").read_bytes() == (figs / "frames.png").read_bytes()


def test_write_figures_returns_data_and_paths(tiny, tmp_path):
    summary = {"seed": 7, "mode": "unicycle", "controller": "kanayama"}
    res = write_figures(tiny, summary, tmp_path / "f", ("pdf",))
    assert list(res) == list(FIGURES)
    for name, r in res.items():
        assert [p.name for p in r["paths"]] == [f"{name}.pdf"]
        assert r["paths"][0].read_bytes().startswith(b"%PDF")
    assert res["survival"]["data"]["killed"][-1] == 1


def test_point_mass_runs_have_no_tracking_figure(tiny, tmp_path):
    summary = {"seed": 7, "mode": "point-mass", "controller": "kanayama"}
    res = write_figures(tiny, summary, tmp_path, ("png",))
    assert "tracking_error" not in res and not (tmp_path / "tracking_error.png").exists()
    assert sorted(p.name for p in tmp_path.iterdir()) == \
        sorted(f"{n}.png" for n in FIGURES if n != "tracking_error")


# -- a hand-made trajectory with known answers (conftest.tiny) --------------------------

def test_tiny_survival(tiny):
    d = survival_data(tiny)
    assert d["alive"].tolist() == [3, 3, 3, 2, 1, 1]
    assert d["killed"].tolist() == [0, 0, 0, 1, 1, 1]
    assert d["escaped"].tolist() == [0, 0, 0, 0, 1, 1]


def test_tiny_state_segments(tiny):
    d = state_segments(tiny)
    # frame i + 1's state covers [t_i, t_{i+1})
    assert d["segments"][0] == [(0.0, 0.5, 0), (0.5, 1.0, 1), (1.0, 1.5, 3), (1.5, 2.0, 0),
                                (2.0, 2.5, 4)]
    assert d["segments"][1] == [(0.0, 1.5, 1), (1.5, 2.0, 0), (2.0, 2.5, 4)]
    assert d["initial"].tolist() == [0, 0]
    assert d["kills"] == [[], [1.5]]


def test_tiny_tracking_counts_only_moving_prey(tiny):
    d = tracking_data(tiny)
    assert d["t"].tolist() == [0.5, 1.0, 1.5, 2.0, 2.5]
    # prey 0 is dead from frame 3: it moved in the steps starting at frames 0, 1, 2
    assert d["prey_n"].tolist() == [3, 3, 3, 2, 2]
    assert d["pred_n"].tolist() == [2] * 5
    np.testing.assert_allclose(d["prey_position"], 0.1)
    np.testing.assert_allclose(d["pred_heading"], 0.4)


def test_tiny_estimation_is_the_recorded_errors(tiny):
    d = estimation_data(tiny)
    assert (d["food"] == 0.5).all() and (d["cog"] == 0.25).all()


def test_tiny_event_frames_fall_back_in_order(tiny, tmp_path):
    tr = tiny
    picks = plot_frames(tr, tmp_path / "frames.png", "tiny")
    idx = dict(picks)
    assert [i for _, i in picks] == sorted(i for _, i in picks)
    assert idx["chase"] == 1 and idx["ring"] == 2 and idx["first attack"] == 3
    assert idx["break-out"] == 3 and idx["chase again"] == 4 and idx["end"] == 5
    # no ring again: it falls back to the chase; the one kill came before, in order
    assert idx["ring again"] == 4 and idx["last kill"] == 4


def test_no_kill_no_ring_still_eight_ordered_frames(tiny):
    tr = tiny
    tr["pred_state"] = np.zeros_like(tr["pred_state"])
    tr["prey_alive"][:] = True
    tr["kill_time"][:] = np.nan
    tr["killer"][:] = -1
    picks = event_frames(tr)
    assert len(picks) == 8
    assert [i for _, i in picks] == sorted(i for _, i in picks)
    assert all(0 <= i < 6 for _, i in picks)



def test_state_diagram_draws_the_table_the_rules_run(tmp_path):
    from baitball.models.predators import STATE_NAMES, TRANSITIONS
    from baitball.viz.figures import plot_state_diagram
    drawn = plot_state_diagram(tmp_path / "sd", ("png", "svg"))
    assert drawn == [(STATE_NAMES[a], STATE_NAMES[b], g) for a, b, g in TRANSITIONS]
    with Image.open(tmp_path / "sd.png") as im:
        assert im.format == "PNG" and min(im.size) > 200
    svg = (tmp_path / "sd.svg").read_text()
    assert all(g.replace(">", "&gt;").replace("<", "&lt;") in svg for _, _, g in TRANSITIONS)
