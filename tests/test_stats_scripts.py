"""The statistics of the scripts behind docs/model.md: ``scripts/dt_convergence.py``'s
paired differences and Holm correction, and ``scripts/controllers.py``'s speed ratio,
against hand computations; ``scripts/regime.py`` end to end on one seed, its preset cell
against a run of the preset."""

from __future__ import annotations

import importlib.util
import math
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


def _script(name):
    if str(ROOT / "scripts") not in sys.path:  # the scripts import each other
        sys.path.insert(0, str(ROOT / "scripts"))
    spec = importlib.util.spec_from_file_location(name, ROOT / "scripts" / f"{name}.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def test_paired_z_is_the_mean_difference_in_its_standard_errors():
    import numpy as np
    dt = _script("dt_convergence")
    # differences 1, 2, 3: mean 2, sd 1, se 1/sqrt(3)
    assert dt.paired_z(np.array([1.0, 2.0, 3.0]), np.zeros(3)) == pytest.approx(
        2.0 * math.sqrt(3.0))
    assert dt.paired_z(np.array([5.0, 5.0]), np.array([5.0, 5.0])) == 0.0  # no spread
    # the pairing: a shared seed effect cancels
    x = np.array([10.0, 20.0, 30.0, 40.0])
    assert dt.paired_z(x + 1.0, x) == 0.0


def test_holm_adjusts_by_the_step_down_rule():
    dt = _script("dt_convergence")
    # sorted 0.005, 0.01, 0.03, 0.04 times 4, 3, 2, 1: 0.02, 0.03, 0.06, 0.04 -> the
    # running maximum 0.02, 0.03, 0.06, 0.06, given back in the input's order
    assert dt.holm([0.01, 0.04, 0.03, 0.005]) == pytest.approx([0.03, 0.06, 0.06, 0.02])
    assert dt.holm([0.5, 0.9]) == pytest.approx([1.0, 1.0])           # capped at 1
    assert dt.holm([0.2]) == pytest.approx([0.2])                     # one test: as is


def test_holm_is_the_closed_form_maximum():
    import numpy as np
    dt = _script("dt_convergence")
    rng = np.random.default_rng(3)
    p = rng.uniform(0, 0.2, 9).tolist()
    m, s = len(p), sorted(p)
    want = [max(min(1.0, (m - i) * s[i]) for i in range(s.index(v) + 1)) for v in p]
    assert dt.holm(p) == pytest.approx(want)


@pytest.mark.slow
def test_regime_map_end_to_end(tmp_path):
    out = tmp_path / "regime.png"
    r = subprocess.run([sys.executable, str(ROOT / "scripts" / "regime.py"), "--seeds", "1",
                        "--mode", "point-mass", "--out", str(out)],
                       capture_output=True, text=True, timeout=900)
    assert r.returncode == 0, r.stderr
    rows = [[c.strip() for c in line.split("|")[1:-1]] for line in r.stdout.splitlines()
            if line.startswith("| ") and line[2].isdigit()]
    assert len(rows) == 25 and out.stat().st_size > 0
    for pod, v, ratio, share, survivors, both, resolved in rows:
        assert float(ratio) == pytest.approx(1.0 / float(v), abs=0.005)
        assert 0.0 <= float(share) <= 1.0 and 0.0 <= float(survivors) <= 16.0
    # the preset's cell is the preset's run
    from baitball.config import load_config
    from baitball.recorder import simulate
    s = simulate(load_config("paper", overrides=["sim.mode=point-mass"]), [0],
                 record=False)[0].summary
    cell = next(row for row in rows if row[0] == "6" and row[1] == "1.3")
    assert float(cell[3]) == pytest.approx(s["killed"] / 16, abs=0.005)
    assert float(cell[4]) == pytest.approx(s["escaped"] + s["alive"], abs=0.05)


def test_speed_ratio_pools_the_commanded_steps_of_vehicles_in_play():
    import numpy as np
    from types import SimpleNamespace
    ctl = _script("controllers")
    # two prey over three frames (the first is skipped): prey 0 commanded 1 m/s and
    # flying 0.5 then 0.7; prey 1 commanded 2 m/s, flying 2, then escaped; a command
    # under 0.05 m/s does not count
    cmd = np.array([[[9, 0], [9, 0]], [[1, 0], [0, 2]], [[0, 1], [0, 2]]], float)
    vel = np.array([[[9, 0], [9, 0]], [[0.5, 0], [0, 2]], [[0, 0.7], [0, 1]]], float)
    tr = {"prey_vel_cmd": cmd, "prey_vel": vel,
          "prey_alive": np.ones((3, 2), bool),
          "prey_escaped": np.array([[0, 0], [0, 0], [0, 1]], bool)}
    run = SimpleNamespace(trajectory=tr)
    assert ctl.speed_ratio([run], "prey") == pytest.approx((0.5 + 2 + 0.7) / (1 + 2 + 1))
    cmd[2, 0] = [0.01, 0.0]
    assert ctl.speed_ratio([run], "prey") == pytest.approx((0.5 + 2) / (1 + 2))


def test_learning_acceptance_is_paired_and_holm_adjusted(capsys):
    from scipy import stats
    learning = _script("learning")
    paper = [{"kills": 14.0 + (i % 3), "food_time": 200.0 + i, "kill_rate": 6.0 + i % 2}
             for i in range(10)]
    learned = [{"kills": e["kills"] - 1.0 - 0.1 * (i % 2), "food_time": e["food_time"] + 5 + 10 * (-1) ** i,
                "kill_rate": e["kill_rate"]} for i, e in enumerate(paper)]
    rep = {"episodes": {"learned": learned, "paper": paper},
           "results": {"learned": {"fed": {"mean": 0.6}}}}
    learning.acceptance({"evade": rep, "hunt": rep})
    out = capsys.readouterr().out
    p = stats.ttest_rel([e["kills"] for e in learned], [e["kills"] for e in paper],
                        alternative="less").pvalue
    # the smallest of three p-values is multiplied by three (Holm's first step); the
    # pod's kill rate, no different at all, has no evidence (p = 1)
    q = stats.ttest_rel([e["food_time"] for e in learned], [e["food_time"] for e in paper],
                        alternative="greater").pvalue
    assert f"| evade | kills | less | -1.05 | {p:.2g} | {3 * p:.2g} |" in out
    # the next is multiplied by two
    assert f"| evade | food_time | greater | +5.00 | {q:.2g} | {2 * q:.2g} |" in out
    assert "| hunt | kill_rate | greater | +0.00 | 1 | 1 |" in out
    assert "ends 60% of the episodes" in out
