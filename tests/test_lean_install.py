"""What ``make demo`` installs is enough for what it runs: the paper scenario with its
figures and the tracking case import no module of an extra, and a command that needs one
says so in one line."""

from __future__ import annotations

import json
import subprocess
import sys

import pytest

#: The top-level modules the extras bring (pyproject.toml), none of which the core needs
EXTRAS = ("torch", "torchrl", "tensordict", "stable_baselines3", "tensorboard", "dask",
          "distributed", "pandas", "pyarrow", "gymnasium", "pettingzoo", "vmas", "mpe2",
          "imageio", "imageio_ffmpeg", "pytest", "hypothesis", "playwright", "tomli_w")

PROBE = """
import json, sys
from baitball import cli
status = [cli.main(sys.argv[1:]), cli.main(["track", "--out", sys.argv[-1] + "-track"])]
print(json.dumps({"status": status, "modules": sorted({m.split(".")[0] for m in sys.modules})}))
"""


@pytest.mark.slow  # a `baitball run` with its figures and the tracking case, in a process
def test_the_demo_imports_no_extra(tmp_path):
    out = tmp_path / "paper"
    r = subprocess.run([sys.executable, "-c", PROBE, "run", "--preset", "paper", "--quiet",
                        "--set", "sim.t_max=4", "--out", str(out)],
                       capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    got = json.loads(r.stdout.strip().splitlines()[-1])
    assert got["status"] == [0, 0]
    assert (out / "figures" / "frames.png").is_file() and (out / "summary.json").is_file()
    assert (tmp_path / "paper-track" / "tracking.png").is_file()
    assert sorted(set(EXTRAS) & set(got["modules"])) == []
    assert {"numba", "matplotlib", "shapely"} <= set(got["modules"])   # the probe sees imports


def test_mp4_without_the_viz_extra_is_one_line(tmp_path):
    code = ("import sys; sys.modules['imageio_ffmpeg'] = None; from baitball import cli; "
            "sys.exit(cli.main(sys.argv[1:]))")
    (tmp_path / "run").mkdir()     # refused before the run is read
    r = subprocess.run([sys.executable, "-c", code, "animate", str(tmp_path / "run"),
                        "--format", "mp4", "--out", str(tmp_path / "h.mp4")],
                       capture_output=True, text=True)
    assert r.returncode == 2
    assert r.stderr.strip() == ("baitball animate: error: --format mp4 needs the viz extra "
                                "(imageio-ffmpeg not installed): pip install 'baitball[viz]'")
    assert not (tmp_path / "h.mp4").exists()
