"""Strict types in the configuration, and one rule for seeds everywhere."""

from __future__ import annotations

import argparse

import numpy as np
import pytest

from baitball.commands._common import seed_type
from baitball.config import MAX_MAGNITUDE, Config, ConfigError, load_config, validate
from baitball.recorder import simulate


def _load(tmp_path, name, text):
    path = tmp_path / name
    path.write_text(text)
    return load_config("paper", path)


@pytest.mark.parametrize("override, field", [
    ("prey.count=true", "prey.count"),            # a boolean is no count
    ("predators.count=yes", "predators.count"),   # YAML 1.1's boolean
    ("prey.count=16.0", "prey.count"),            # nor is a float
    ('prey.count="16"', "prey.count"),            # nor a string
    ("sim.dt='0.1'", "sim.dt"),                   # a quoted number is a string
    ("sim.dt=true", "sim.dt"),
    ("food.position=!!set {1, 2}", "food.position"),   # a set has no order
    ("food.position=[1, 2, 3]", "food.position"),
    ("food.position=[true, 2]", "food.position"),
    ("food.position=\"1,2\"", "food.position"),
    ("prey.start.center={x: 1, y: 2}", "prey.start.center"),
])
def test_loose_values_are_refused(override, field):
    with pytest.raises(ConfigError, match=field):
        load_config("paper", overrides=[override])


def test_numbers_as_files_and_the_command_line_write_them_still_load(tmp_path):
    cfg = load_config("paper", overrides=["prey.count=32", "sim.dt=1e-3", "sim.t_max=30",
                                          "food.position=[0, 5]", "prey.r_kill=1E-1"])
    assert (cfg.prey.count, cfg.sim.dt, cfg.food.position, cfg.prey.r_kill) == \
        (32, 0.001, (0.0, 5.0), 0.1)
    assert isinstance(cfg.food.position[0], float)
    # ints for floats, from YAML and TOML
    y = _load(tmp_path, "c.yaml", "sim: {t_max: 40, dt: 1e-2}\nfood: {position: [1, 2]}\n")
    t = _load(tmp_path, "c.toml", "[sim]\nt_max = 40\ndt = 1e-2\n[food]\nposition = [1, 2]\n")
    assert y == t and y.sim.t_max == 40.0 and y.sim.dt == 0.01 and y.food.position == (1.0, 2.0)
    # the written config.yaml loads back to the same configuration
    from baitball.config import dump_yaml
    assert _load(tmp_path, "back.yaml", dump_yaml(y)) == y


def test_numpy_scalars_of_the_api_are_numbers():
    from baitball.config import Prey, Sim
    assert Sim(dt=np.float64(0.05), t_max=np.int64(20)).t_max == 20.0
    assert Prey(count=np.int64(7)).count == 7
    with pytest.raises(ValueError):
        Prey(count=np.bool_(True))


def test_duplicate_merge_keys_are_refused(tmp_path):
    text = ("a: &a {dt: 0.1}\nb: &b {dt: 0.2}\n"
            "sim:\n  <<: *a\n  <<: *b\n")
    with pytest.raises(ConfigError, match=r"dup.yaml: malformed YAML .*duplicate key '<<'"):
        _load(tmp_path, "dup.yaml", text)


@pytest.mark.parametrize("key", ["sim.arena", "prey.r_c", "predators.r_sense",
                                 "controller.paper.k1", "predators.v_max", "prey.start.spacing"])
def test_magnitudes_are_bounded(key):
    # the bound itself (a start grid of one prey has no extent: any spacing fits)
    one = ["prey.count=1"] if key == "prey.start.spacing" else []
    load_config("paper", overrides=[*one, f"{key}={MAX_MAGNITUDE}"])
    with pytest.raises(ConfigError, match=key.replace(".", r"\.")):
        load_config("paper", overrides=[f"{key}={MAX_MAGNITUDE * 10}"])


def test_positions_are_bounded_each_coordinate():
    load_config("paper", overrides=[f"food.position=[{-MAX_MAGNITUDE}, {MAX_MAGNITUDE}]"])
    for bad in ("[1e308, 1e308]", "[0, -2e6]"):
        with pytest.raises(ConfigError, match="food.position: each coordinate must be within"):
            load_config("paper", overrides=[f"food.position={bad}"])


def test_nesting_too_deep_is_one_line(tmp_path):
    with pytest.raises(ConfigError, match="nested too deeply|malformed"):
        _load(tmp_path, "deep.yaml", "sim: " + "[" * 5000 + "]" * 5000 + "\n")
    with pytest.raises(ConfigError):
        validate({"sim": {"dt": [[[[[]]]]]}})


# -- seeds ------------------------------------------------------------------------------

GOOD = [0, 7, 2 ** 63 + 5, 2 ** 80, np.uint64(2 ** 63 + 1), np.int32(3)]
BAD = [-1, 1.0, 1.5, True, np.bool_(False), "3", None, [1], np.float64(2.0)]


def _entry_points(seed):
    """Every place that takes an episode seed, each called with ``seed``."""
    from baitball.sweep.spec import parse_spec
    import baitball.envs  # noqa: F401 - registers the environments
    from baitball.envs import parallel_env
    from baitball.envs.gym_env import HuntEnv

    cfg = load_config("paper", overrides=["sim.mode=point-mass", "sim.t_max=0.2"])

    def cli():
        return seed_type(str(seed)) if isinstance(seed, (int, np.integer)) and \
            not isinstance(seed, (bool, np.bool_)) else seed_type(repr(seed))

    def sweep(tmp):
        import json
        spec = tmp / "s.yaml"
        spec.write_text(f"seeds: 1\nroot_seed: {json.dumps(seed if not isinstance(seed, np.generic) else seed.item())}\n")
        return parse_spec(spec)

    return {
        "run --seed": cli,
        "simulate": lambda tmp: simulate(cfg, [seed], record=False),
        "sweep root_seed": sweep,
        "gym reset": lambda tmp: HuntEnv(learners="predators", sim__mode="point-mass",
                                         sim__t_max=0.2).reset(seed=seed),
        "parallel reset": lambda tmp: parallel_env(learners="prey", sim__mode="point-mass",
                                                   sim__t_max=0.2).reset(seed=seed),
    }


@pytest.mark.parametrize("seed", GOOD, ids=repr)
def test_every_entry_point_takes_every_non_negative_integer(seed, tmp_path):
    for name, call in _entry_points(seed).items():
        call(tmp_path) if name != "run --seed" else call()


@pytest.mark.parametrize("seed", BAD, ids=repr)
def test_every_entry_point_refuses_the_rest(seed, tmp_path):
    for name, call in _entry_points(seed).items():
        if name == "sweep root_seed" and isinstance(seed, (np.generic, list)) \
                and not isinstance(seed, np.bool_):
            continue  # a YAML file cannot hold a numpy scalar
        if seed is None and name.endswith("reset"):
            continue  # reset(seed=None) is Gymnasium's "draw the next seed"
        with pytest.raises((ValueError, argparse.ArgumentTypeError, ConfigError)):
            call(tmp_path) if name != "run --seed" else call()


def test_a_large_seed_gives_one_run_everywhere():
    cfg = load_config("paper", overrides=["sim.mode=point-mass", "sim.t_max=3"])
    seed = 2 ** 70 + 3
    a = simulate(cfg, seed, record=False)[0].summary
    b = simulate(cfg, [np.uint64(5), seed], record=False)[1].summary
    assert a == b and a["seed"] == seed
    assert Config  # the schema module is the one loaded
