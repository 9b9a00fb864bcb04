"""The append-only table: flattening, torn lines, no duplicates, exact floats."""

import json
import math

import pandas as pd
import pytest

from baitball.sweep.store import (JOURNAL, Journal, StoreError, export_parquet, flatten,
                                  make_row, read_rows, read_runs)

SUMMARY = {
    "seed": 12, "killed": 3, "t_end": 54.300000000000004, "end_reason": "resolved",
    "kill_times": [1.5, 2.25], "transitions": [[0.1, 2, "S0", "S1"]],
    "time_in_state": {"S0": 0.1, "S1": 2.0}, "min_prey_distance": None,
    "tracking_rms": {"prey": {"position": 0.125, "speed_ratio": None}},
    "weird": float("nan"),
}


def rows(n, start=0):
    return [make_row(i, i // 2, i % 2, {"predators.count": 4 + i % 2, "prey.r_d": 1 / 3},
                     dict(SUMMARY, seed=100 + i)) for i in range(start, start + n)]


def test_flatten():
    flat = flatten(SUMMARY)
    assert flat["time_in_state.S0"] == 0.1 and flat["time_in_state.S1"] == 2.0
    assert flat["tracking_rms.prey.position"] == 0.125
    assert flat["tracking_rms.prey.speed_ratio"] is None
    assert flat["kill_times"] == [1.5, 2.25] and flat["transitions"] == [[0.1, 2, "S0", "S1"]]
    assert flat["weird"] is None and flat["min_prey_distance"] is None
    assert "time_in_state" not in flat
    assert flatten({"tracking_rms": None}) == {"tracking_rms": None}


def test_row_layout():
    r = rows(1)[0]
    assert list(r)[:5] == ["run", "point", "replicate", "predators.count", "prey.r_d"]
    assert r["seed"] == 100


def test_append_and_read_back_exactly(tmp_path):
    with Journal(tmp_path) as j:
        assert j.append(rows(3)) == 3
        assert j.append(rows(2, start=3)) == 2
    got = read_rows(tmp_path)
    assert got == rows(5)  # floats round-trip bit for bit
    df = read_runs(tmp_path)
    assert list(df["run"]) == [0, 1, 2, 3, 4]
    assert df["t_end"].dtype == float and df["t_end"].iloc[0] == 54.300000000000004
    assert df["prey.r_d"].iloc[0] == 1 / 3
    assert df["kill_times"].iloc[0] == [1.5, 2.25]
    # pandas reads the file directly too
    direct = pd.read_json(tmp_path / JOURNAL, lines=True)
    assert len(direct) == 5 and set(direct["run"]) == set(range(5))


def test_no_duplicates(tmp_path):
    with Journal(tmp_path) as j:
        j.append(rows(3))
        assert j.append(rows(4)) == 1  # runs 0-2 are in the table already
    with Journal(tmp_path) as j:
        assert set(j.done) == {0, 1, 2, 3}
        assert j.append(rows(2)) == 0
    lines = (tmp_path / JOURNAL).read_bytes().splitlines()
    assert len(lines) == 4


@pytest.mark.parametrize("cut", [1, 17, -2])
def test_torn_last_line(tmp_path, cut):
    """A write cut anywhere leaves a prefix; the torn line is ignored, then cut off."""
    with Journal(tmp_path) as j:
        j.append(rows(3))
    path = tmp_path / JOURNAL
    whole = path.read_bytes()
    extra = (json.dumps(rows(1, start=3)[0]) + "\n").encode()
    path.write_bytes(whole + extra[:cut])
    assert read_rows(tmp_path) == rows(3)
    with Journal(tmp_path) as j:
        assert set(j.done) == {0, 1, 2}
        assert path.read_bytes() == whole  # the torn tail is gone before appending
        j.append(rows(2, start=3))
    assert read_rows(tmp_path) == rows(5)


def test_damaged_middle_line_is_an_error(tmp_path):
    with Journal(tmp_path) as j:
        j.append(rows(3))
    path = tmp_path / JOURNAL
    lines = path.read_bytes().splitlines(keepends=True)
    lines[1] = b'{"run": 1, "oops\n'
    path.write_bytes(b"".join(lines))
    with pytest.raises(StoreError, match="line 2 is damaged"):
        read_rows(tmp_path)
    with pytest.raises(StoreError, match="line 2"):
        Journal(tmp_path)


def test_reader_keeps_first_of_a_duplicated_run(tmp_path):
    a, b = rows(1)[0], dict(rows(1)[0], killed=99)
    (tmp_path / JOURNAL).write_text(json.dumps(a) + "\n" + json.dumps(b) + "\n")
    assert read_rows(tmp_path) == [a]


def test_parquet_export(tmp_path):
    with Journal(tmp_path) as j:
        j.append(rows(4)[::-1])
    path = export_parquet(tmp_path)
    pq = pd.read_parquet(path)
    df = read_runs(tmp_path)
    assert list(pq["run"]) == [0, 1, 2, 3]
    for col in ("seed", "t_end", "prey.r_d", "time_in_state.S1"):
        assert list(pq[col]) == list(df[col])
    assert [json.loads(v) for v in pq["kill_times"]] == list(df["kill_times"])
    assert pq["min_prey_distance"].isna().all()
    assert math.isnan(pq["weird"].iloc[0]) if pq["weird"].dtype == float \
        else pq["weird"].isna().all()
