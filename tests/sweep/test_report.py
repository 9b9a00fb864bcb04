"""Report statistics against independent references, grouping, table and plots."""

import math

import numpy as np
import pandas as pd
import pytest
from scipy import stats

from baitball.sweep.report import (ALL, format_table, mean_ci, plot_key, ratio_ci,
                                   summarize)


def test_mean_ci_matches_scipy_t_test_interval():
    x = np.array([0.1, 0.5, 0.25, 0.75, 0.4, 0.3, 0.6])
    m, lo, hi, n = mean_ci(x)
    ci = stats.ttest_1samp(x, 0.0).confidence_interval(0.95)
    assert n == 7 and m == pytest.approx(x.mean(), abs=1e-15)
    assert lo == pytest.approx(ci.low, rel=1e-12) and hi == pytest.approx(ci.high, rel=1e-12)


def test_mean_ci_edge_cases():
    assert mean_ci([0.5, 0.5, 0.5])[1:3] == (0.5, 0.5)  # no spread, no width
    m, lo, hi, n = mean_ci([2.0, np.nan])  # NaN (censored) samples are left out
    assert (m, n) == (2.0, 1) and math.isnan(lo) and math.isnan(hi)
    assert mean_ci([])[3] == 0 and math.isnan(mean_ci([])[0])


def test_ratio_ci_closed_forms():
    k = np.array([1, 2, 3, 4, 0])
    r, lo, hi, n = ratio_ci(2 * k, k)  # attacks exactly twice the kills: no spread
    assert (r, lo, hi, n) == (2.0, 2.0, 2.0, 5)
    assert math.isnan(ratio_ci([3, 1], [0, 0])[0])  # no kill at all


def test_ratio_ci_against_a_loop():
    a, k = [3, 1, 4, 1, 5, 9, 2, 6], [1, 1, 2, 0, 3, 4, 1, 2]
    n = len(a)
    r = sum(a) / sum(k)
    z = [ai - r * ki for ai, ki in zip(a, k)]
    zbar = sum(z) / n
    s = math.sqrt(sum((zi - zbar) ** 2 for zi in z) / (n - 1))
    half = stats.t.ppf(0.975, n - 1) * s / (math.sqrt(n) * (sum(k) / n))
    got = ratio_ci(a, k)
    assert got[0] == pytest.approx(r, rel=1e-14)
    assert got[1] == pytest.approx(r - half, rel=1e-12)
    assert got[2] == pytest.approx(r + half, rel=1e-12)


def synthetic(n_per=4):
    """Runs of a 2-value grid key x 10 random draws, with figures known by construction."""
    rng = np.random.default_rng(0)
    rows = []
    lam = rng.uniform(1.0, 2.0, size=10)
    for count in (4, 6):
        for j, lv in enumerate(lam):
            for k in range(n_per):
                killed = count + k % 2
                rows.append({"run": len(rows), "predators.count": count,
                             "predators.lambda": lv, "n_prey": 16, "killed": killed,
                             "escaped": 16 - killed - 2, "attacks": 2 * killed,
                             "t_end": 50.0 + k if k < 3 else 300.0,
                             "end_reason": "resolved" if k < 3 else "t_max"})
    manifest = {"keys": ["predators.count", "predators.lambda"],
                "grid_keys": ["predators.count"], "random_keys": ["predators.lambda"],
                "points": [{"predators.count": c, "predators.lambda": lv}
                           for c in (4, 6) for lv in lam]}
    return pd.DataFrame(rows), manifest


def test_summarize_groups_and_values():
    df, manifest = synthetic()
    t = summarize(df, manifest, bins=5)
    every = t[t["key"] == ALL].iloc[0]
    assert every["n"] == 80
    assert every["attacks_per_kill"] == 2.0 and every["attacks_per_kill_lo"] == 2.0
    assert every["resolved_ratio"] == pytest.approx(0.75)
    assert every["time_to_resolution"] == pytest.approx(51.0)  # t_max runs are censored
    assert every["time_to_resolution_n"] == 60
    grid = t[t["key"] == "predators.count"]
    assert list(grid["value"]) == ["4", "6"] and list(grid["n"]) == [40, 40]
    for _, row in grid.iterrows():
        c = int(row["value"])
        assert row["kill_ratio"] == pytest.approx((c + 0.5) / 16)
        assert row["escape_ratio"] == pytest.approx((16 - c - 0.5 - 2) / 16)
        ref = stats.ttest_1samp(df[df["predators.count"] == c]["killed"] / 16, 0)
        ci = ref.confidence_interval(0.95)
        assert row["kill_ratio_lo"] == pytest.approx(ci.low)
        assert row["kill_ratio_hi"] == pytest.approx(ci.high)
    rnd = t[t["key"] == "predators.lambda"]
    assert len(rnd) == 5 and rnd["n"].sum() == 80  # quantile bins of 10 drawn values
    assert list(rnd["x"]) == sorted(rnd["x"])
    text = format_table(t)
    assert len(text.splitlines()) == 1 + len(t)
    assert "kill ratio" in text.splitlines()[0]


def test_string_keys_and_few_values():
    df, manifest = synthetic()
    df["prey.weights"] = np.where(df["run"] % 2 == 0, "uniform", "metropolis")
    manifest = dict(manifest, keys=manifest["keys"] + ["prey.weights"],
                    random_keys=manifest["random_keys"] + ["prey.weights"])
    t = summarize(df, manifest)
    w = t[t["key"] == "prey.weights"]
    assert sorted(w["value"]) == ["metropolis", "uniform"] and w["x"].isna().all()


def test_plots(tmp_path):
    df, manifest = synthetic()
    df["prey.weights"] = np.where(df["run"] % 2 == 0, "uniform", "metropolis")
    manifest["keys"].append("prey.weights")
    manifest["random_keys"].append("prey.weights")
    t = summarize(df, manifest)
    for key in manifest["keys"]:
        path = tmp_path / f"{key}.png"
        plot_key(t, key, path)
        assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and path.stat().st_size > 10_000


def tournament(seeds=4):
    """Runs of a 3 x 2 grid of strategy keys with known figures: cell (i, j) kills
    ``4 i + j + k % 2`` of 16, and its runs resolve at ``60 + 10 i + j + k`` except
    replicate 3 of cell (2, 1), at t_max."""
    preds, prey = ["paper", "pure-pursuit", "wolf-pack"], ["paper", "couzin"]
    rows = []
    for i, a in enumerate(preds):
        for j, b in enumerate(prey):
            for k in range(seeds):
                late = (i, j, k) == (2, 1, 3)
                rows.append({"run": len(rows), "predators.strategy": a, "prey.strategy": b,
                             "n_prey": 16, "killed": 4 * i + j + k % 2, "escaped": 0,
                             "attacks": 0, "t_end": 300.0 if late else 60.0 + 10 * i + j + k,
                             "end_reason": "t_max" if late else "resolved"})
    manifest = {"keys": ["predators.strategy", "prey.strategy"], "random_keys": [],
                "points": [{"predators.strategy": a, "prey.strategy": b}
                           for a in preds for b in prey]}
    return pd.DataFrame(rows), manifest


def test_matrix_keys_only_for_a_grid_of_two_strategy_keys():
    from baitball.sweep.report import matrix_keys
    _, manifest = tournament()
    assert matrix_keys(manifest) == ("predators.strategy", "prey.strategy")
    assert matrix_keys(dict(manifest, keys=["prey.strategy", "predators.strategy"])) == \
        ("prey.strategy", "predators.strategy")
    assert matrix_keys(synthetic()[1]) is None
    assert matrix_keys(dict(manifest, keys=["predators.strategy", "sim.mode"])) is None
    assert matrix_keys(dict(manifest, keys=manifest["keys"] + ["prey.r_d"],
                            random_keys=["prey.r_d"])) is not None     # marginalised


def test_matrix_cells_against_a_groupby(tmp_path):
    from baitball.sweep.report import format_matrix, matrix, plot_matrix
    df, manifest = tournament()
    cells = matrix(df, manifest, "predators.strategy", "prey.strategy")
    assert list(zip(cells["predators.strategy"], cells["prey.strategy"])) == \
        [(p["predators.strategy"], p["prey.strategy"]) for p in manifest["points"]]
    for (i, j), (_, c) in zip([(i, j) for i in range(3) for j in range(2)], cells.iterrows()):
        g = df[(df["predators.strategy"] == c["predators.strategy"])
               & (df["prey.strategy"] == c["prey.strategy"])]
        assert c["n"] == 4
        assert c["kill_ratio"] == pytest.approx((4 * i + j + 0.5) / 16)
        ci = stats.ttest_1samp(g["killed"] / 16, 0).confidence_interval(0.95)
        assert (c["kill_ratio_lo"], c["kill_ratio_hi"]) == (pytest.approx(ci.low),
                                                            pytest.approx(ci.high))
        n_res = 3 if (i, j) == (2, 1) else 4
        assert c["time_to_resolution_n"] == n_res
        assert c["time_to_resolution"] == pytest.approx(60 + 10 * i + j + (n_res - 1) / 2)
    text = format_matrix(cells, "predators.strategy", "prey.strategy")
    kill, time = text.split("\n\n")
    assert kill.splitlines()[0].split()[-2:] == ["paper", "couzin"]
    assert len(kill.splitlines()) == 4 and "wolf-pack" in kill.splitlines()[3]
    assert time.splitlines()[3].rstrip().endswith("(3/4)")
    path = tmp_path / "matrix.png"
    plot_matrix(cells, "predators.strategy", "prey.strategy", path)
    assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and path.stat().st_size > 10_000


def test_report_command_writes_the_matrix_of_a_tournament(tmp_path, capsys):
    import argparse

    from baitball.commands import report
    from baitball.sweep.runner import run_sweep
    from baitball.sweep.spec import parse_spec
    (tmp_path / "s.yaml").write_text(
        "base: {set: {sim.mode: point-mass, sim.t_max: 3, prey.count: 3, predators.count: 2}}\n"
        "grid: {predators.strategy: [paper, janosov], prey.strategy: [paper, vicsek]}\n"
        "seeds: 2\n")
    run_sweep(parse_spec(tmp_path / "s.yaml"), tmp_path / "sweep", workers=1, quiet=True)
    args = argparse.Namespace(dir=str(tmp_path / "sweep"), out=None, bins=5, no_plots=False)
    assert report.main(args) == 0
    out = capsys.readouterr().out
    assert "kill ratio: predators.strategy \\ prey.strategy" in out
    got = sorted(p.name for p in (tmp_path / "sweep" / "report").iterdir()
                 if p.name != ".baitball.json")  # the report directory's marker
    assert got == ["matrix.csv", "matrix.png", "predators.strategy.png", "prey.strategy.png",
                   "report.csv"]
    assert len(pd.read_csv(tmp_path / "sweep" / "report" / "matrix.csv")) == 4


# -- what leaves for spreadsheets, terminals and figures ---------------------------------

@pytest.mark.parametrize("cell, want", [
    ("=HYPERLINK(\"http://x\",\"y\")", "'=HYPERLINK(\"http://x\",\"y\")"),
    ("+cmd|' /C calc'!A0", "'+cmd|' /C calc'!A0"),
    ("-2+3", "'-2+3"), ("@SUM(A1)", "'@SUM(A1)"), ("\tx", "'\tx"), ("\rx", "'\rx"),
    # numbers and plain words stay as they are
    ("-1.5", "-1.5"), ("+2", "+2"), ("-3e-05", "-3e-05"), ("-inf", "-inf"),
    ("uniform", "uniform"), ("a=b", "a=b"), ("", ""),
])
def test_csv_cells_starting_like_a_formula_are_quoted(cell, want):
    from baitball.sweep.report import csv_cell
    assert csv_cell(cell) == want


def test_report_csv_carries_no_formula_and_keeps_its_numbers():
    import csv
    import io

    from baitball.sweep.report import to_csv
    df, manifest = synthetic()
    hostile = '=HYPERLINK("http://evil","click")'
    df["prey.weights"] = np.where(df["run"] % 2 == 0, hostile, "-1.25")
    manifest = dict(manifest, keys=manifest["keys"] + ["prey.weights"],
                    random_keys=manifest["random_keys"] + ["prey.weights"])
    t = summarize(df, manifest)
    rows = list(csv.reader(io.StringIO(to_csv(t).decode())))
    head, body = rows[0], rows[1:]
    assert len(body) == len(t)
    for row in body:
        for cell in row:
            assert not cell.startswith(("=", "+", "@", "\t", "\r")), cell
            if cell.startswith("-"):
                float(cell)  # a number, never "-" followed by a formula
    values = [r[head.index("value")] for r in body if r[head.index("key")] == "prey.weights"]
    assert sorted(values) == ["'" + hostile, "-1.25"]
    # the numeric columns read back as the same numbers
    got = pd.read_csv(io.StringIO(to_csv(t).decode()))
    assert np.allclose(got["kill_ratio"], t["kill_ratio"], equal_nan=True)


def test_the_terminal_table_escapes_control_characters():
    df, manifest = synthetic()
    df["prey.weights"] = np.where(df["run"] % 2 == 0, "a\x1b[2J\x07b", "c\u202ed")
    manifest = dict(manifest, keys=manifest["keys"] + ["prey.weights"],
                    random_keys=manifest["random_keys"] + ["prey.weights"])
    text = format_table(summarize(df, manifest))
    assert "\x1b" not in text and "\x07" not in text and "\u202e" not in text
    assert "a\\x1b[2J\\x07b" in text and "c\\u202ed" in text


def test_plots_draw_mathtext_of_a_key_or_value_as_text(tmp_path):
    from baitball.sweep.report import matrix, plot_matrix
    df, manifest = synthetic()
    df["prey.weights"] = np.where(df["run"] % 2 == 0, r"$\frac{a}{$", "$x^$")
    manifest["keys"].append("prey.weights")
    manifest["random_keys"].append("prey.weights")
    t = summarize(df, manifest)
    plot_key(t, "prey.weights", tmp_path / "w.png", title=r"$\sqrt{$ title")
    assert (tmp_path / "w.png").read_bytes()[:4] == b"\x89PNG"
    df2, m2 = tournament()
    df2["prey.strategy"] = df2["prey.strategy"].map({"paper": r"$\frac{$", "couzin": "ok"})
    m2["points"] = [dict(p, **{"prey.strategy": {"paper": r"$\frac{$", "couzin": "ok"}[
        p["prey.strategy"]]}) for p in m2["points"]]
    cells = matrix(df2, m2, "predators.strategy", "prey.strategy")
    plot_matrix(cells, "predators.strategy", "prey.strategy", tmp_path / "m.png")
    assert (tmp_path / "m.png").read_bytes()[:4] == b"\x89PNG"
