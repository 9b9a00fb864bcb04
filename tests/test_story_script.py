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
