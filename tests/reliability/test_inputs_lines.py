"""One line for every bad input: policy metadata, huge integers, sweep ranges at the
edges of int64 and float, mathtext in labels, a closed standard output, an unwritable
numba cache, and error lines that quote a bad value short."""

from __future__ import annotations

import contextlib
import io
import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest
import torch

from baitball import cli
from baitball.errors import ConfigError, short
from baitball.storage import write_marker

SRC = Path(__file__).resolve().parents[2] / "src"


def bb(*argv, cwd=None):
    out, err = io.StringIO(), io.StringIO()
    here = os.getcwd()
    if cwd:
        os.chdir(cwd)
    try:
        with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
            try:
                code = cli.main([str(a) for a in argv])
            except SystemExit as exc:
                code = exc.code
    finally:
        os.chdir(here)
    return code, out.getvalue(), err.getvalue()


def one_line(result, status=2, *words, longest=600):
    code, out, err = result
    lines = err.splitlines()
    assert code == status, err
    assert len(lines) == 1 and lines[0].startswith("baitball"), err
    assert "Traceback" not in err and "internal error" not in err, err
    assert len(lines[0]) <= longest, lines[0][:500]
    for w in words:
        assert w in lines[0], lines[0]
    return lines[0]


@pytest.fixture(scope="module")
def tiny_run(tmp_path_factory):
    d = tmp_path_factory.mktemp("lines") / "run"
    code, out, err = bb("run", "--set", "sim.mode=point-mass", "--set", "sim.t_max=3",
                        "--set", "prey.count=4", "--set", "predators.count=2", "--quiet",
                        "--no-plots", "--out", d)
    assert code == 0, err
    return d


# -- policy metadata ------------------------------------------------------------------------

def _policy(tmp_path, meta=None, drop=(), weights=None, top=None):
    from baitball.learning.policy import FORMAT, shipped
    base = torch.load(shipped()["evade"], weights_only=True)  # an MLP (hunt's is linear)
    m = {k: v for k, v in {**base["meta"], **(meta or {})}.items() if k not in drop}
    data = {"format": FORMAT, "meta": m,
            "weights": base["weights"] if weights is None else weights, **(top or {})}
    path = tmp_path / "p.pt"
    torch.save(data, path)
    return path


@pytest.mark.parametrize("meta, drop, words", [
    ({"obs_dim": "50"}, (), ["meta.obs_dim", "integer"]),
    ({"obs_dim": -3}, (), ["meta.obs_dim", "greater than"]),
    ({"obs_dim": float("nan")}, (), ["meta.obs_dim"]),
    ({"obs_dim": True}, (), ["meta.obs_dim"]),
    ({"hidden": [64, -1]}, (), ["hidden.1"]),
    ({"hidden": [64.0, 64.0]}, (), ["meta.hidden.0"]),
    ({"hidden": "64"}, (), ["meta.hidden"]),
    ({"hidden": [4096] * 16}, (), ["hidden", "weights"]),
    ({"activation": "gelu"}, (), ["meta.activation"]),
    ({"squash": None}, (), ["meta.squash"]),
    ({"team": "crowd"}, (), ["meta.team"]),
    ({"colour": "red"}, (), ["meta.colour", "unknown key"]),
    ({"obs": {"k_prey": 4, "k_predators": 3, "radius": None, "k_obstacles": 0,
              "extra": 1}}, (), ["meta.obs.extra", "unknown key"]),
    ({"obs": {"k_prey": -4, "k_predators": 3, "radius": None, "k_obstacles": 0}}, (),
     ["meta.obs.k_prey"]),
    ({"obs": {"k_prey": 4, "k_predators": 3, "radius": float("nan"), "k_obstacles": 0}},
     (), ["meta.obs.radius"]),
    # the layout of a world with obstacles (3 surfaces listed): 62 values, not 50
    ({"obs": {"k_prey": 4, "k_predators": 3, "radius": None, "k_obstacles": 3}}, (),
     ["obs_dim", "62"]),
    ({}, ("obs",), ["meta.obs", "required"]),
    ({"task": "x" * 2_000_000}, (), ["meta.task"]),
])
def test_malformed_policy_metadata_is_one_line_naming_the_field(tmp_path, meta, drop, words):
    from baitball.learning.policy import Policy
    p = _policy(tmp_path, meta, drop)
    with pytest.raises(ConfigError) as info:
        Policy.load(p)
    line = str(info.value)
    assert "\n" not in line and len(line) < 400, line[:500]
    assert str(p) in line
    for w in words:
        assert w in line, line


def test_policy_weights_must_match_the_metadata(tmp_path):
    from baitball.learning.policy import Policy, shipped
    w = torch.load(shipped()["evade"], weights_only=True)["weights"]
    for weights, word in (({**w, "0.weight": torch.zeros(64, 51)}, "0.weight"),
                          ({k: v for k, v in w.items() if k != "4.bias"}, "4.bias"),
                          ({**w, "9.weight": torch.zeros(1)}, "9.weight"),
                          ({**w, "0.bias": torch.full((64,), float("nan"))}, "NaN"),
                          ({**w, "0.bias": torch.zeros(64, dtype=torch.int64)}, "floats")):
        with pytest.raises(ConfigError, match=word):
            Policy.load(_policy(tmp_path, weights=weights))


def test_a_bad_policy_through_the_command_line_is_one_line(tmp_path):
    p = _policy(tmp_path, {"obs_dim": float("nan")})
    one_line(bb("evaluate", p, "--episodes", "1", "--out", tmp_path / "e.json"), 2,
             "meta.obs_dim")


def test_the_shipped_policies_still_load():
    from baitball.learning.policy import Policy, shipped
    for name in shipped():
        p = Policy.load(name)
        assert p.meta["obs_dim"] == p.obs_spec.dim == 50


# -- integers, strings and values quoted short -------------------------------------------------

@pytest.mark.parametrize("argv, words", [
    (["--set", "prey.count=" + "9" * 5000], ["prey.count", "5000"]),
    (["--set", "sim.dt=-" + "9" * 5000], ["sim.dt"]),
    (["--seed", "9" * 5000], ["--seed", "digits"]),
    (["--set", "x" * 900_000 + "=1"], ["unknown key"]),
    (["--set", "sim.mode=" + "m" * 2_000_000], ["sim.mode"]),
])
def test_huge_values_on_the_command_line_are_quoted_short(tmp_path, argv, words):
    one_line(bb("run", *argv, "--out", tmp_path / "o"), 2, *words)


def test_a_yaml_integer_of_thousands_of_digits_is_one_line(tmp_path):
    f = tmp_path / "c.yaml"
    f.write_text("prey:\n  count: " + "1" * 5000 + "\n")
    one_line(bb("run", "--config", f, "--out", tmp_path / "o"), 2, "c.yaml", "integer")
    t = tmp_path / "c.toml"
    t.write_text("[prey]\ncount = " + "1" * 5000 + "\n")
    one_line(bb("run", "--config", t, "--out", tmp_path / "o"), 2, "c.toml")


def test_short_never_echoes_a_value_whole():
    assert len(short("x" * 2_000_000)) < 100
    assert len(short(10 ** 5000)) < 100 and "5000 digits" in short(10 ** 5000)
    assert len(short([["y" * 10 ** 6] * 10 ** 3])) < 200
    assert "\x1b" not in short("\x1b[2J") and "\\x1b" in short("\x1b[2J")


@pytest.mark.parametrize("ranges, words", [
    ("predators.lambda: {uniform: [-1.7976931348623157e308, 1.7976931348623157e308]}",
     ["predators.lambda", "less than or equal"]),
    ("predators.lambda: {loguniform: [5e-324, 1.7976931348623157e308]}",
     ["predators.lambda"]),
    ("predators.count: {integers: [-9223372036854775808, 9223372036854775807]}",
     ["predators.count"]),
    ("predators.count: {integers: [0, 99999999999999999999999]}",
     ["predators.count.integers", "2^63"]),
    ("predators.count: {integers: [-" + "9" * 400 + ", 3]}",
     ["s.yaml", "integer of 401 characters"]),
    ("predators.lambda: {uniform: [0, " + "9" * 400 + "]}", ["s.yaml", "integer"]),
])
def test_random_ranges_at_the_edges_are_one_line(tmp_path, ranges, words):
    f = tmp_path / "s.yaml"
    f.write_text(f"seeds: 1\nrandom: {{samples: 4, ranges: {{{ranges}}}}}\n")
    one_line(bb("sweep", f, "--dry-run", "--out", tmp_path / "sw"), 2, *words)


def test_a_huge_value_in_a_spec_is_quoted_short(tmp_path):
    f = tmp_path / "s.yaml"
    f.write_text("seeds: 1\ngrid: {sim.mode: [" + "v" * 900_000 + "]}\n")
    one_line(bb("sweep", f, "--dry-run", "--out", tmp_path / "sw"), 2, "sim.mode")
    f.write_text("seeds: 1\ngrid:\n  ? " + "k" * 900_000 + "\n  : [1]\n")
    one_line(bb("sweep", f, "--dry-run", "--out", tmp_path / "sw"), 2, "unknown key")


@pytest.mark.parametrize("text, words", [
    # the same key as a dotted name and in a nested table
    ("grid: {predators.count: [4, 5], predators: {count: [6]}}", ["predators.count", "twice"]),
    ("random: {samples: 2, ranges: {predators.lambda: {uniform: [1, 2]}, "
     "predators: {lambda: {uniform: [1, 3]}}}}", ["predators.lambda", "twice"]),
    # YAML's own duplicate key
    ("grid: {predators.count: [4, 5], predators.count: [6]}", ["duplicate key"]),
])
def test_a_key_given_twice_in_a_spec_is_one_line(tmp_path, text, words):
    f = tmp_path / "s.yaml"
    f.write_text("seeds: 1\n" + text + "\n")
    one_line(bb("sweep", f, "--dry-run", "--out", tmp_path / "sw"), 2, *words)


def test_control_characters_of_a_key_never_reach_the_terminal(tmp_path):
    f = tmp_path / "s.yaml"
    f.write_text('seeds: 1\ngrid: {"predators.count\\x1b[2J\\x07": [4, 5]}\n')
    line = one_line(bb("sweep", f, "--dry-run", "--out", tmp_path / "sw"), 2, "unknown key")
    assert "\x1b" not in line and "\x07" not in line and "\\x1b[2J" in line


# -- labels ---------------------------------------------------------------------------------

def test_mathtext_in_a_summary_is_drawn_as_text(tiny_run, tmp_path):
    d = tmp_path / "run"
    shutil.copytree(tiny_run, d)
    s = json.loads((d / "summary.json").read_text())
    s["controller"] = r"$\frac{a}{$"
    (d / "summary.json").write_text(json.dumps(s))
    write_marker(d, "run")  # the altered run as its own: the label is what is at stake
    assert bb("plot", d, "--quiet", "--format", "png")[0] == 0
    code, out, err = bb("animate", d, "--quiet", "--end", "0.5", "--out", tmp_path / "c.gif")
    assert code == 0, err


# -- standard output, the numba cache ---------------------------------------------------------

def _env():
    return {**os.environ, "PYTHONPATH": str(SRC)}


@pytest.mark.parametrize("how", ["closed", "read-only"])
def test_a_closed_or_unwritable_stdout_is_one_line(tmp_path, how):
    spec = tmp_path / "s.yaml"
    spec.write_text("seeds: 2\ngrid: {predators.count: [4, 5]}\n")
    argv = [sys.executable, "-m", "baitball.cli", "sweep", str(spec), "--dry-run"]
    if how == "closed":
        p = subprocess.run(argv, env=_env(), stderr=subprocess.PIPE, text=True, timeout=300,
                           stdout=subprocess.DEVNULL, preexec_fn=lambda: os.close(1))
    else:
        with open(os.devnull, "rb") as ro:  # fd 1 open for reading: writes fail, EBADF
            p = subprocess.run(argv, env=_env(), stderr=subprocess.PIPE, text=True,
                               timeout=300, stdout=ro)
    lines = p.stderr.splitlines()
    assert p.returncode == 1, p.stderr
    assert lines == [f"baitball sweep: error: standard output not writable "
                     f"({'closed' if how == 'closed' else 'bad file descriptor'}); its "
                     "lines are lost"], p.stderr


def test_the_numba_cache_falls_back_when_home_is_not_writable(tmp_path):
    env = {k: v for k, v in _env().items() if k not in ("XDG_CACHE_HOME", "NUMBA_CACHE_DIR")}
    env.update(HOME="/proc/no-home", TMPDIR=str(tmp_path))
    code = "import baitball.models, numba; print(numba.config.CACHE_DIR)"
    p = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True,
                       timeout=300)
    assert p.returncode == 0, p.stderr
    d = Path(p.stdout.strip())
    assert d.is_relative_to(tmp_path) and d.is_dir(), d
    assert os.access(d, os.W_OK)
    env["XDG_CACHE_HOME"] = "/proc/no-cache"
    p = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True,
                       timeout=300)
    assert Path(p.stdout.strip()).is_relative_to(tmp_path), p.stdout


def test_a_2_mb_string_in_a_sweep_row_is_not_echoed_whole(tmp_path):
    from baitball.sweep.runner import run_sweep
    from baitball.sweep.spec import parse_spec
    (tmp_path / "s.yaml").write_text(
        "base: {set: {sim.mode: point-mass, sim.t_max: 1, prey.count: 3, predators.count: 2}}\n"
        "grid: {predators.count: [2, 3]}\nseeds: 1\n")
    run_sweep(parse_spec(tmp_path / "s.yaml"), tmp_path / "sweep", workers=1, quiet=True)
    rows = tmp_path / "sweep" / "runs.jsonl"
    lines = rows.read_text().splitlines()
    row = json.loads(lines[0])
    row["predators.count"] = "\x1b[2J=HYPERLINK(" + "x" * 2_000_000
    lines[0] = json.dumps(row)
    rows.write_text("\n".join(lines) + "\n")
    line = one_line(bb("report", tmp_path / "sweep", "--no-plots"), 2, "runs.jsonl",
                    longest=cli.MAX_LINE)
    assert "\x1b" not in line


@pytest.mark.parametrize("episodes", [str(10 ** 20), str(2 ** 63)])
def test_evaluate_of_more_episodes_than_it_may_fly_is_one_line(tmp_path, episodes):
    code, out, err = bb("evaluate", "hunt", "--episodes", episodes, "--out",
                        tmp_path / "e.json")
    assert code == 2 and out == "", err
    assert err.splitlines() == [err.strip()] and "--episodes" in err, err
    assert "internal error" not in err and not (tmp_path / "e.json").exists()
