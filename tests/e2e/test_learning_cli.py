"""``baitball train``, ``evaluate`` and ``run --prey-policy`` end to end, as a user runs
them: each task through each interface, for a few thousand steps."""

from __future__ import annotations

import csv
import json
import subprocess
import sys

import pytest

SMALL = ["sim.mode=point-mass", "sim.t_max=12", "prey.count=6", "predators.count=3",
         "prey.start.cols=3", "predators.start.cols=3"]
SETS = [a for kv in SMALL for a in ("--set", kv)]


def bb(*args):
    return subprocess.run([sys.executable, "-m", "baitball.cli", *args], capture_output=True,
                          text=True, timeout=900)


def train(out, task, interface, seed=0, steps=3000, algo="ppo"):
    return bb("train", task, "--algo", algo, "--interface", interface, "--steps", str(steps),
              "--seed", str(seed), "--episodes", "2", "--eval-episodes", "2", "--out",
              str(out), "--quiet", *SETS)


def curve(d):
    with open(d / "curve.csv") as f:
        return list(csv.DictReader(f))


@pytest.mark.slow
@pytest.mark.parametrize("interface", ["sb3", "torchrl"])
@pytest.mark.parametrize("task, flag", [("hunt", "--predator-policy"),
                                        ("evade", "--prey-policy"),
                                        ("duel", "--prey-policy")])
def test_train_evaluate_replay(tmp_path, task, flag, interface):
    d = tmp_path / "t"
    r = train(d, task, interface)
    assert r.returncode == 0, r.stderr
    for name in ("config.yaml", "train.json", "policy.pt", "best.pt", "curve.csv", "tb"):
        assert (d / name).exists(), name
    rows = curve(d)
    assert rows and int(rows[-1]["steps"]) >= 3000
    assert json.loads((d / "train.json").read_text())["interface"] == interface
    r = bb("evaluate", str(d), "--episodes", "3")
    assert r.returncode == 0, r.stderr
    rep = json.loads((d / "evaluation.json").read_text())
    # the held-out seeds by default
    assert rep["seeds"] == [1000, 1001, 1002] and set(rep["results"]) == {"learned", "paper", "random"}
    run = tmp_path / "run"
    r = bb("run", flag, str(d / "policy.pt"), "--out", str(run), "--quiet", *SETS)
    assert r.returncode == 0, r.stderr
    summary = json.loads((run / "summary.json").read_text())
    assert summary["policies"], summary
    assert (run / "frames.png").is_file() and (run / "trajectory.npz").is_file()


@pytest.mark.slow
def test_train_cem_evaluate_replay_with_the_decisions(tmp_path):
    from baitball.config import load_config
    from baitball.learning.policy import Policy

    d = tmp_path / "t"
    r = train(d, "hunt", "sb3", algo="cem")
    assert r.returncode == 0, r.stderr
    meta = json.loads((d / "train.json").read_text())
    assert meta["algo"] == "cem" and meta["interface"] == "engine" and (d / "cem.json").is_file()
    decisions = Policy.load(d).decisions
    r = bb("evaluate", str(d), "--episodes", "2")
    assert r.returncode == 0, r.stderr
    assert "learned decisions: predators.after_attack" in r.stdout
    assert json.loads((d / "evaluation.json").read_text())["decisions"] == decisions
    run = tmp_path / "run"
    r = bb("run", "--predator-policy", str(d), "--out", str(run), "--quiet", "--no-plots",
           *SETS)
    assert r.returncode == 0, r.stderr
    # the run's resolved configuration is the one flown: the decisions set
    flown = load_config(None, run / "config.yaml")
    for key, value in decisions.items():
        section, name = key.split(".")
        got = getattr(getattr(flown, section), "lambda_" if name == "lambda" else name)
        assert got == value, key


@pytest.mark.slow
def test_same_seed_same_learning_curve(tmp_path):
    a, b = tmp_path / "a", tmp_path / "b"
    for d in (a, b):
        assert train(d, "evade", "sb3", seed=3, steps=4000).returncode == 0
    strip = lambda rows: [{k: v for k, v in r.items() if k != "wall_s"} for r in rows]
    assert strip(curve(a)) == strip(curve(b))
    assert (a / "policy.pt").read_bytes() == (b / "policy.pt").read_bytes()
    # another seed: another policy (its evaluations can agree: a school in its first
    # steps of training may be eaten alike)
    c = tmp_path / "c"
    assert train(c, "evade", "sb3", seed=4, steps=4000).returncode == 0
    assert (c / "policy.pt").read_bytes() != (a / "policy.pt").read_bytes()


@pytest.mark.parametrize("args, message", [
    (["train", "chase"], "invalid choice: 'chase'"),
    (["train", "hunt", "--steps", "0"], "--steps: must be >= 1"),
    (["train", "hunt", "--set", "prey.count=-2"], "prey.count"),
    (["train", "hunt", "--resume", "--set", "prey.count=4"],
     "--resume: the training goes on with its own configuration"),
    (["train", "hunt", "--resume", "--out", "nothing-here"],
     "resume: nothing-here holds no training to resume (train.json missing)"),
    (["evaluate", "missing.pt"], "policy missing.pt: no such file"),
    (["run", "--prey-policy", "missing.pt"], "policy missing.pt: no such file"),
])
def test_bad_input_is_one_line(tmp_path, args, message):
    r = subprocess.run([sys.executable, "-m", "baitball.cli", *args], capture_output=True,
                       text=True, cwd=tmp_path, timeout=300)
    assert r.returncode == 2, r.stderr
    assert message in r.stderr and len(r.stderr.strip().splitlines()) == 1, r.stderr
    assert "Traceback" not in r.stderr


def test_a_yaml_file_is_not_a_policy(tmp_path):
    p = tmp_path / "cfg.yaml"
    p.write_text("sim:\n  dt: 0.1\n")
    r = bb("evaluate", str(p))
    assert r.returncode == 2 and "not a readable baitball policy" in r.stderr
    assert not (tmp_path / "cfg.evaluation.json").exists()


def test_the_command_line_loads_no_torch_before_a_learning_command():
    """Every command parses its arguments without torch (a second per command)."""
    code = ("import sys, baitball.cli as c; c.build_parser(); "
            "print(sorted(m for m in ('torch', 'stable_baselines3', 'torchrl') if m in sys.modules))")
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert r.returncode == 0 and r.stdout.strip() == "[]", r.stdout + r.stderr
