"""Sweep specs: canonical enumeration, seeds from one root, and refusals before any run."""

import itertools
import textwrap

import numpy as np
import pytest

from baitball.config import ConfigError
from baitball.sweep.spec import parse_spec, run_seed


def write(tmp_path, text, name="spec.yaml"):
    p = tmp_path / name
    p.write_text(textwrap.dedent(text))
    return p


BASIC = """
    base:
      preset: paper
      set: {sim.mode: point-mass, sim.t_max: 30}
    grid:
      predators.count: [4, 6, 8]
      prey.weights: [uniform, metropolis]
    random:
      samples: 3
      ranges:
        predators.lambda: {uniform: [1.1, 1.5]}
        prey.count: {integers: [10, 12]}
        controller.kind: {choice: [paper, kanayama]}
        prey.r_d: {loguniform: [1.0, 2.2]}
    seeds: 4
    root_seed: 99
"""


def reference_seed(root, i):
    """Run i's seed through SeedSequence.spawn, written independently of run_seed."""
    child = np.random.SeedSequence(root).spawn(1)[0].spawn(i + 1)[i]
    return int(child.generate_state(1, dtype=np.uint64)[0]) // 2


def test_canonical_enumeration_and_configs(tmp_path):
    spec = parse_spec(write(tmp_path, BASIC))
    assert spec.keys == ["predators.count", "prey.weights",
                         "controller.kind", "predators.lambda", "prey.count", "prey.r_d"]
    assert len(spec.points) == 3 * 2 * 3 and spec.n_runs == 18 * 4
    combos = list(itertools.product([4, 6, 8], ["uniform", "metropolis"]))
    for p in spec.points:
        g, j = divmod(p.index, 3)
        assert (p.values["predators.count"], p.values["prey.weights"]) == combos[g]
        # sample j draws the same values at every grid point
        assert {k: p.values[k] for k in spec.ranges} == \
            {k: spec.points[j].values[k] for k in spec.ranges}
        cfg = p.config
        assert cfg.predators.count == p.values["predators.count"]
        assert cfg.prey.weights == p.values["prey.weights"]
        assert cfg.predators.lambda_ == p.values["predators.lambda"]
        assert cfg.prey.count == p.values["prey.count"]
        assert cfg.controller.kind == p.values["controller.kind"]
        assert cfg.sim.mode == "point-mass" and cfg.sim.t_max == 30
    runs = spec.runs()
    assert [r.index for r in runs] == list(range(spec.n_runs))
    assert all(r.index == r.point * 4 + r.replicate for r in runs)


def test_random_draws_in_range_and_stable(tmp_path):
    spec = parse_spec(write(tmp_path, BASIC.replace("samples: 3", "samples: 40")))
    vals = {k: [p.values[k] for p in spec.points[:40]] for k in spec.ranges}
    assert all(1.1 <= v < 1.5 and isinstance(v, float) for v in vals["predators.lambda"])
    assert set(vals["prey.count"]) == {10, 11, 12}  # both ends included
    assert set(vals["controller.kind"]) == {"paper", "kanayama"}
    assert all(1.0 <= v <= 2.2 for v in vals["prey.r_d"])
    # sample j does not depend on how many samples are drawn
    small = parse_spec(write(tmp_path, BASIC, "small.yaml"))
    assert [p.values for p in small.points[:3]] == [p.values for p in spec.points[:3]]


def test_seeds_derive_from_the_root_alone(tmp_path):
    spec = parse_spec(write(tmp_path, BASIC))
    seeds = [r.seed for r in spec.runs()]
    assert seeds == [reference_seed(99, i) for i in range(spec.n_runs)]
    assert len(set(seeds)) == len(seeds)
    assert all(0 <= s < 2 ** 63 for s in seeds)
    assert run_seed(99, 5) == seeds[5]
    other = parse_spec(write(tmp_path, BASIC.replace("root_seed: 99", "root_seed: 100"), "o.yaml"))
    assert not set(seeds) & {r.seed for r in other.runs()}


def test_common_seeds(tmp_path):
    spec = parse_spec(write(tmp_path, textwrap.dedent(BASIC) + "common_seeds: true\n"))
    for r in spec.runs():
        assert r.seed == reference_seed(99, r.replicate)


def test_toml_equals_yaml(tmp_path):
    toml = write(tmp_path, """
        seeds = 4
        root_seed = 99
        [base]
        preset = "paper"
        [base.set]
        "sim.mode" = "point-mass"
        "sim.t_max" = 30
        [grid.predators]
        count = [4, 6, 8]
        [grid]
        "prey.weights" = ["uniform", "metropolis"]
        [random]
        samples = 3
        [random.ranges]
        "predators.lambda" = {uniform = [1.1, 1.5]}
        "prey.count" = {integers = [10, 12]}
        "controller.kind" = {choice = ["paper", "kanayama"]}
        "prey.r_d" = {loguniform = [1.0, 2.2]}
    """, "spec.toml")
    a, b = parse_spec(toml), parse_spec(write(tmp_path, BASIC))
    assert [p.values for p in a.points] == [p.values for p in b.points]
    assert a.runs() == b.runs()
    assert a.base == b.base


def test_base_config_file_relative_to_the_spec(tmp_path):
    (tmp_path / "sub").mkdir()
    (tmp_path / "sub" / "cfg.yaml").write_text("predators:\n  count: 3\n")
    spec = parse_spec(write(tmp_path, """
        base: {preset: paper, config: cfg.yaml, set: ["sim.mode=point-mass"]}
        seeds: 2
    """, "sub/spec.yaml"))
    assert len(spec.points) == 1 and spec.keys == []
    assert spec.points[0].config.predators.count == 3
    assert spec.points[0].config.sim.mode == "point-mass"


@pytest.mark.parametrize("body, words", [
    ("grid: {predators.lamda: [1, 2]}\nseeds: 2", ["grid", "predators.lamda", "unknown key"]),
    ("grid: {predator.count: [1, 2]}\nseeds: 2", ["predator.count", "unknown key"]),
    ("base: {set: {prey.cont: 3}}\nseeds: 2", ["base", "prey.cont", "unknown key"]),
    ("base: {set: ['prey.cont=3']}\nseeds: 2", ["base", "prey.cont", "unknown key"]),
    ("base: {preset: nope}\nseeds: 2", ["base", "unknown preset"]),
    ("random: {samples: 2, ranges: {predators.lamda: {uniform: [0, 1]}}}\nseeds: 2",
     ["random.ranges", "predators.lamda", "unknown key"]),
    ("grids: {prey.count: [3]}\nseeds: 2", ["grids", "unknown key"]),
    ("grid: {}\nseeds: 2", ["grid", "empty"]),
    ("grid:\nseeds: 2", ["grid", "empty"]),
    ("grid: {prey.count: []}\nseeds: 2", ["grid.prey.count", "empty list"]),
    ("grid: {prey.count: 3}\nseeds: 2", ["grid.prey.count", "list of values"]),
    ("seeds: -3", ["seeds", ">= 1", "-3"]),
    ("seeds: 0", ["seeds", ">= 1"]),
    ("seeds: true", ["seeds", "integer"]),
    ("seeds: 2.5", ["seeds", "integer"]),
    ("grid: {prey.count: [3]}", ["seeds", "missing"]),
    ("seeds: 2\nroot_seed: -1", ["root_seed", ">= 0"]),
    ("seeds: 2\nrandom: {samples: 0, ranges: {prey.r: {uniform: [0.5, 1]}}}",
     ["random.samples", ">= 1"]),
    ("seeds: 2\nrandom: {samples: 2, ranges: {prey.r: {uniform: [1, 0.5]}}}",
     ["prey.r", "low < high"]),
    ("seeds: 2\nrandom: {samples: 2, ranges: {prey.r: {loguniform: [0, 1]}}}",
     ["prey.r", "> 0"]),
    ("seeds: 2\nrandom: {samples: 2, ranges: {prey.r: {gauss: [0, 1]}}}",
     ["prey.r", "range"]),
    ("seeds: 2\nrandom: {samples: 2, ranges: {}}", ["random.ranges", "empty"]),
    ("seeds: 2\ngrid: {prey.r: [1]}\nrandom: {samples: 1, ranges: {prey.r: {uniform: [1, 2]}}}",
     ["prey.r", "both"]),
    ("seeds: 2\ngrid: {predators.count: [6, 0]}", ["point 1", "predators.count", "greater"]),
    ("seeds: 2\ngrid: {prey.start: [1], prey.start.jitter: [0.1]}", ["prey.start.jitter",
                                                                   "inside"]),
    ("[1, 2]", ["mapping"]),
    ("grid: {a: [1, 2]\nseeds: 2", ["malformed YAML"]),
])
def test_bad_specs_refused_with_one_line(tmp_path, body, words):
    path = write(tmp_path, body)
    with pytest.raises(ConfigError) as err:
        parse_spec(path)
    msg = str(err.value)
    assert "\n" not in msg and str(path) in msg
    for w in words:
        assert w in msg, (w, msg)


def test_bad_files(tmp_path):
    with pytest.raises(ConfigError, match="no such file"):
        parse_spec(tmp_path / "missing.yaml")
    with pytest.raises(ConfigError, match="malformed TOML"):
        parse_spec(write(tmp_path, "seeds = = 2", "s.toml"))
    with pytest.raises(ConfigError, match="empty sweep spec"):
        parse_spec(write(tmp_path, "", "e.yaml"))
    with pytest.raises(ConfigError, match="directory"):
        parse_spec(tmp_path)


def test_uniform_draws_stay_in_range_at_the_float_edges_and_unchanged_elsewhere():
    import math

    import numpy as np

    from baitball.sweep.spec import _draw, _sample_rng
    big = 1.7976931348623157e308
    for j in range(50):
        x = _draw(_sample_rng(7, j), "uniform", [-big, big])
        assert math.isfinite(x) and -big <= x <= big
        y = _draw(_sample_rng(7, j), "loguniform", [5e-324, big])
        assert math.isfinite(y) and 5e-324 <= y <= big
        # an ordinary range draws what numpy's uniform draws: old sweeps keep their points
        ref = float(np.random.Generator(np.random.PCG64(np.random.SeedSequence(
            7, spawn_key=(1, j)))).uniform(1.0, 1.6))
        assert _draw(_sample_rng(7, j), "uniform", [1.0, 1.6]) == ref
        assert _draw(_sample_rng(7, j), "integers", [-2 ** 63, 2 ** 63 - 1]) in \
            range(-2 ** 63, 2 ** 63)
