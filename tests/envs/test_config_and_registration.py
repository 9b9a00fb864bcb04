"""Configuration of the environments, learner sets, and ``baitball/Hunt-v0`` registration."""

from __future__ import annotations

import subprocess
import sys

import pytest

from baitball.config import ConfigError, load_config
from baitball.envs import HuntEnv, parallel_env
from baitball.envs.core import build_config


def test_override_spellings_agree(tmp_path):
    ref = load_config(overrides=["prey.count=4", "sim.mode=point-mass", "prey.lambda=0.5"])
    f = tmp_path / "c.yaml"
    f.write_text("prey:\n  count: 4\n  lambda: 0.5\nsim:\n  mode: point-mass\n")
    forms = [
        build_config(None, {"prey__count": 4, "sim__mode": "point-mass", "prey__lambda": 0.5}),
        build_config({"prey.count": 4, "sim.mode": "point-mass", "prey.lambda": 0.5}),
        build_config({"prey": {"count": 4, "lambda": 0.5}, "sim": {"mode": "point-mass"}}),
        build_config(load_config(), {"prey__count": 4, "sim__mode": "point-mass",
                                     "prey__lambda": 0.5}),
        build_config(str(f)),
        build_config(f),
    ]
    for cfg in forms:
        assert cfg == ref
    env = parallel_env(learners="prey", prey__count=4, sim__mode="point-mass", prey__lambda=0.5)
    assert env.cfg == ref and env.possible_agents == [f"prey_{k}" for k in range(4)]


def test_config_errors_name_the_field():
    with pytest.raises(ConfigError, match="prey.count"):
        parallel_env(prey__count=0)
    with pytest.raises(ConfigError, match="prey.speed: unknown key"):
        parallel_env(prey__speed=1.0)
    with pytest.raises(ConfigError, match="no such file"):
        HuntEnv("does-not-exist.yaml")
    with pytest.raises(TypeError, match="unexpected option 'speed'"):
        parallel_env(speed=1.0)
    with pytest.raises(ConfigError, match="'prey..count': empty key"):
        parallel_env(prey____count=1)
    with pytest.raises(ConfigError, match="'prey.': empty key"):
        build_config({"prey.": 1})


def test_learner_sets():
    cfg = load_config(overrides=["prey.count=3", "predators.count=2"])
    names = lambda learners: parallel_env(cfg, learners).possible_agents
    assert names("predators") == ["predator_0", "predator_1"]
    assert names("prey") == ["prey_0", "prey_1", "prey_2"]
    assert names("all") == ["predator_0", "predator_1", "prey_0", "prey_1", "prey_2"]
    assert names(["prey_2", "predator_1"]) == ["prey_2", "predator_1"]
    assert names("prey_1") == ["prey_1"]
    env = parallel_env(cfg, ["prey_2", "predator_1"])
    assert list(env.core.vehicles) == [2, 3 + 1]
    for bad, msg in [("wolves", "not 'predators'"), (["prey_3"], "unknown agent 'prey_3'"),
                     ([], "empty"), (["prey_0", "prey_0"], "twice")]:
        with pytest.raises(ValueError, match=msg):
            parallel_env(cfg, bad)


def _python(code: str) -> str:
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    return out.stdout.strip()


def test_import_baitball_is_light_and_installs_no_hook():
    code = ("import sys\n"
            "before = list(sys.meta_path)\n"
            "import baitball\n"
            "print(sys.meta_path == before, 'gymnasium' in sys.modules, 'numpy' in sys.modules)\n"
            "import gymnasium\n"                   # nothing waits for it
            "print('baitball/Hunt-v0' in gymnasium.registry)")
    assert _python(code).splitlines() == ["True False False", "False"]


MAKE_BOTH = ("env = gymnasium.make(ID, learners='prey_0', sim__mode='point-mass')\n"
             "print(env.reset(seed=0)[0].shape)\n"
             "envs = gymnasium.make_vec(ID, num_envs=2, learners='prey_0', sim__mode='point-mass')\n"
             "print(type(envs).__name__, envs.reset(seed=0)[0].shape)\n")


@pytest.mark.parametrize("imports", ["import baitball.envs, gymnasium",
                                     "import gymnasium, baitball.envs"])
def test_import_of_baitball_envs_registers_in_either_order(imports):
    code = ("import warnings; warnings.simplefilter('error')\n"
            f"{imports}\n"
            "import importlib, sys\n"
            "before = list(sys.meta_path)\n"
            "importlib.reload(baitball.envs)\n"  # a second registration is a no-op, no warning
            "baitball.envs.register()\n"
            "assert sys.meta_path == before\n"
            "print(gymnasium.spec('baitball/Hunt-v0').vector_entry_point)\n"
            "ID = 'baitball/Hunt-v0'\n" + MAKE_BOTH)
    assert _python(code).splitlines() == ["baitball.envs.vector_env:HuntVectorEnv", "(50,)",
                                          "HuntVectorEnv (2, 50)"]


def test_a_process_that_imports_only_gymnasium_names_the_module_in_the_id():
    # Gymnasium 1.x loads no plugin entry points; "module:id" imports the module first
    code = ("import warnings; warnings.simplefilter('error')\n"
            "import sys, gymnasium\n"
            "ID = 'baitball.envs:baitball/Hunt-v0'\n" + MAKE_BOTH +
            "print('baitball.envs' in sys.modules)")
    assert _python(code).splitlines() == ["(50,)", "HuntVectorEnv (2, 50)", "True"]


def test_import_of_baitball_envs_without_gymnasium():
    code = ("import sys; sys.modules['gymnasium'] = None\n"   # as if not installed
            "import baitball.envs\n"
            "print(baitball.envs.registration.register_if_installed())")
    assert _python(code) == "False"
