"""End-to-end runs of the ``baitball`` command line, as a user would type them."""

import csv
import json
import subprocess
import sys

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from baitball.models.control import paper


def bb(*args, cwd=None):
    return subprocess.run([sys.executable, "-m", "baitball.cli", *args], capture_output=True,
                          text=True, cwd=cwd)


@pytest.fixture(scope="module")
def paper_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("run") / "seed0"
    r = bb("run", "--preset", "paper", "--seed", "0", "--out", str(out))
    assert r.returncode == 0, r.stderr
    return out


def test_run_writes_every_output(paper_run):
    for name in ("summary.json", "trajectory.npz", "config.yaml", "frames.png"):
        assert (paper_run / name).stat().st_size > 0
    s = json.loads((paper_run / "summary.json").read_text())
    for key in ("seed", "n_prey", "n_predators", "killed", "escaped", "alive", "t_end", "steps",
                "end_reason", "kill_times", "escape_times", "attacks", "time_in_state",
                "transitions", "min_prey_distance", "min_predator_distance", "max_home_error",
                "max_food_error", "tracking_rms", "version"):
        assert key in s
    assert s["killed"] + s["escaped"] + s["alive"] == s["n_prey"] == 16
    assert len(s["kill_times"]) == s["killed"] and len(s["escape_times"]) == s["escaped"]
    assert set(s["time_in_state"]) == {"S0", "S1", "S2", "S3", "RETURN"}
    # time in states adds up to predators x duration
    assert sum(s["time_in_state"].values()) == pytest.approx(6 * s["t_end"])
    with np.load(paper_run / "trajectory.npz") as z:
        T = s["steps"] + 1
        assert z["t"].shape == (T,) and z["prey_pos"].shape == (T, 16, 2)
        assert z["pred_state"].shape == (T, 6)
        # the summary's counts are the trajectory's last frame
        assert (~z["prey_alive"][-1]).sum() == s["killed"]
        assert z["prey_escaped"][-1].sum() == s["escaped"]
        # transitions in the summary are exactly the state changes of the trajectory
        changes = int((np.diff(z["pred_state"].astype(int), axis=0) != 0).sum())
        assert changes == len(s["transitions"])
        for k in z.files:
            if z[k].dtype.kind == "f" and k not in ("kill_time", "escape_time", "cog_est_error"):
                assert np.isfinite(z[k]).all(), k


def test_same_seed_gives_identical_bytes(paper_run, tmp_path):
    out = tmp_path / "again"
    assert bb("run", "--seed", "0", "--out", str(out)).returncode == 0
    for name in ("trajectory.npz", "summary.json", "config.yaml"):
        assert (out / name).read_bytes() == (paper_run / name).read_bytes(), name


def test_resolved_config_reloads_to_the_same_run(paper_run, tmp_path):
    out = tmp_path / "from-config"
    r = bb("run", "--config", str(paper_run / "config.yaml"), "--seed", "0", "--out", str(out))
    assert r.returncode == 0, r.stderr
    assert (out / "summary.json").read_bytes() == (paper_run / "summary.json").read_bytes()


@pytest.mark.parametrize("args, needle", [
    (["--set", "prey.count=-3"], "prey.count"),
    (["--set", "prey.r_d=nan"], "prey.r_d"),
    (["--set", "prey.unknown=1"], "prey.unknown"),
    (["--set", "prey.count"], "KEY=VALUE"),
    (["--config", "missing.yaml"], "missing.yaml"),
    (["--seed", "-1"], "--seed"),
])
def test_bad_input_is_one_line_and_leaves_outputs_alone(paper_run, args, needle):
    def snapshot():
        return {p: (p.read_bytes(), p.stat().st_mtime_ns)
                for p in sorted(paper_run.rglob("*")) if p.is_file()}

    before = snapshot()
    r = bb("run", "--out", str(paper_run), *args)
    assert r.returncode != 0
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and needle in lines[0] and "Traceback" not in r.stderr
    assert snapshot() == before


def test_malformed_config_file(tmp_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text("prey: {count: [\n")
    r = bb("run", "--config", str(bad), "--out", str(tmp_path / "o"))
    assert r.returncode == 2 and "malformed YAML" in r.stderr and len(r.stderr.splitlines()) == 1
    assert not (tmp_path / "o").exists()


def _error_ode(t_eval, e0=(1.0, 0.8, 1.0), v_d=0.5, omega_d=0.5):
    """The paper's error dynamics (eq. 4) under its law (eqs. 5, 6, 10), exact 1/u2."""
    def f(t, e):
        x_e, y_e, th_e = e
        u1, u2 = paper(x_e, y_e, th_e, v_d, omega_d, 0.8, 0.5, 0.0)
        return [v_d * np.cos(th_e) + u2 * y_e - u1, v_d * np.sin(th_e) - u2 * x_e, omega_d - u2]
    sol = solve_ivp(f, (0, t_eval[-1]), e0, t_eval=t_eval, rtol=1e-10, atol=1e-12)
    return sol.y


def test_track_matches_an_independent_ode_solution(tmp_path):
    r = bb("track", "--controller", "paper", "--out", str(tmp_path))
    assert r.returncode == 0, r.stderr
    assert (tmp_path / "tracking.png").stat().st_size > 0
    with open(tmp_path / "tracking.csv") as f:
        rows = list(csv.reader(f))
    assert rows[0] == "t,x_e,y_e,theta_e,u1,u2,x,y,theta,x_r,y_r,theta_r".split(",")
    data = np.array(rows[1:], dtype=float)
    t, err = data[:, 0], data[:, 1:4]
    ref = _error_ode(t)
    assert np.abs(err - ref.T).max() < 1e-2
    late = t >= 20.0
    assert np.abs(err[late]).max() < 1e-2
    v0 = 0.5 * err[:, 2] ** 2
    assert (np.diff(v0) <= 1e-15).all()


def test_help_on_every_command():
    r = bb("--help")
    assert r.returncode == 0
    commands = [c for c in ("run", "track", "plot", "animate", "view", "bench", "sweep",
                            "report") if f"    {c} " in r.stdout or f"    {c}\n" in r.stdout]
    assert {"run", "track"} <= set(commands)
    for c in commands:
        h = bb(c, "--help")
        assert h.returncode == 0 and "usage:" in h.stdout
