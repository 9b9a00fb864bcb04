"""``scripts/story.py --grid``: a grid file's cells run, each printed against the
acceptance, its failing figures named in the table, and the count of failing cells in
the last line and the exit status."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]

GRID = """
base:
  preset: paper
  set:
    prey.start.cols: null
grid:
  sim.mode: [point-mass]
  predators.count: [3]
quadrants:
  NE:
    food.position: [5.657, 5.657]
    predators.start.center: [-6.0, -6.0]
    prey.start.center: [-5.5, 5.5]
  SE:
    food.position: [8.485, -8.485]
    predators.start.center: [-6.0, 6.0]
    prey.start.center: [5.5, 5.5]
seeds: 2
"""


def test_the_grid_prints_every_cell_against_the_acceptance(tmp_path):
    path = tmp_path / "grid.yaml"
    path.write_text(GRID)
    r = subprocess.run([sys.executable, str(ROOT / "scripts" / "story.py"), "--grid",
                        str(path)], capture_output=True, text=True, timeout=600)
    rows = [line for line in r.stdout.splitlines() if line.startswith("| point-mass")]
    assert [row.split("|")[4].strip() for row in rows] == ["NE", "SE"], r.stdout + r.stderr
    assert r.stdout.startswith("2 seeds a cell (0-1)")
    # each cell's fails column names the figures that miss their acceptance; the last
    # line counts the cells with any, and the exit status says whether there is one
    failing = [row for row in rows if row.split("|")[-2].strip() != "-"]
    for row in rows:
        cells = [c.strip() for c in row.split("|")]
        if cells[5] != "100%":
            assert "resolved" in cells[-2]
        if float(cells[6].rstrip("%")) < 80 or float(cells[7].rstrip("%")) < 80:
            assert ("closed ring" in cells[-2]) or ("open water" in cells[-2])
    assert r.stdout.strip().splitlines()[-1] == f"{len(failing)} cells fail"
    assert r.returncode == int(bool(failing))


def _story_module():
    import importlib.util
    spec = importlib.util.spec_from_file_location("story", ROOT / "scripts" / "story.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def _cfg(food, school, pod):
    from baitball.config import load_config
    return load_config("paper", overrides=[
        "predators.count=1", "prey.count=1", f"food.position={list(food)}",
        f"prey.start.center={list(school)}", f"predators.start.center={list(pod)}"])


def test_reach_of_a_school_resting_in_open_water():
    # the school starts at the food, in open water: a predator D away comes within r1 of
    # it at (D - r1) / v_p and it never leaves open water
    r = _story_module().reach(_cfg((0.0, 0.0), (0.0, 0.0), (-8.0, 0.0)))
    v_p = 1.3 / 1.2
    assert r["t_food"] == 0.0 and r["t_leave"] == float("inf") and r["open"]
    assert abs(r["t_meet"] - (8.0 - 4.0) / v_p) <= 0.011


def test_reach_of_a_school_flying_to_a_food_by_the_wall():
    # east along y = 0 from 0 to a food at x = 9, at v_s: it leaves open water at
    # x = 10 - r2 = 7.5, at 7.5 / v_s = 9 s, and rests at the food from 10.8 s; a
    # predator starting at x = -9 is too slow to close on it on the way (needs 20 s) and
    # comes within r1 of it at the food at (18 - 4) / v_p = 12.9 s: too late
    r = _story_module().reach(_cfg((9.0, 0.0), (0.0, 0.0), (-9.0, 0.0)))
    v_s, v_p = 1.0 / 1.2, 1.3 / 1.2
    assert abs(r["t_food"] - 9.0 / v_s) < 1e-9
    assert abs(r["t_leave"] - 7.5 / v_s) <= 0.011
    assert abs(r["t_meet"] - 14.0 / v_p) <= 0.011
    assert r["food_edge"] == 1.0 and not r["open"]


def test_reach_prints_a_row_for_each_pod_and_food_of_the_grid(tmp_path):
    path = tmp_path / "grid.yaml"
    path.write_text(GRID)
    r = subprocess.run([sys.executable, str(ROOT / "scripts" / "story.py"), "--reach",
                        str(path)], capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stderr
    rows = [[c.strip() for c in line.split("|")[1:-1]] for line in r.stdout.splitlines()
            if line.startswith("| 3 |")]
    assert [row[1] for row in rows] == ["NE", "SE"]
    # the NE food is in open water (4.34 m from the edges), the SE one is not (1.52 m)
    assert rows[0][2] == "4.34" and rows[0][4] == "inf"
    assert rows[1][2] == "1.52" and rows[1][4] != "inf"
