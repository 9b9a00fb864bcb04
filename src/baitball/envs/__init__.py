"""Learning interfaces: PettingZoo and Gymnasium environments over the engine.

``parallel_env(config=None, learners="predators", **options)`` builds a PettingZoo
``ParallelEnv``; ``HuntEnv`` is the Gymnasium environment registered as
``baitball/Hunt-v0`` (one learner, or one team as a single agent) and
``HuntVectorEnv`` its vector form over the engine's batch axis. The learners act;
every other vehicle follows its MODEL.md behaviour. See ``docs/envs.md``.

Importing this package registers ``baitball/Hunt-v0`` with Gymnasium when Gymnasium is
installed (see :mod:`baitball.envs.registration`); the names below are imported on first
use, so ``import baitball.envs`` imports neither PettingZoo nor the engine until an
environment class is asked for.
"""

from __future__ import annotations

import importlib

from .registration import register_if_installed as _register_if_installed

_LAZY = {
    "parallel_env": "parallel", "HuntParallelEnv": "parallel",
    "HuntEnv": "gym_env", "HuntVectorEnv": "vector_env",
    "HuntCore": "core", "build_config": "core", "resolve_learners": "core",
    "agent_names": "core", "ObsSpec": "observations", "RewardWeights": "rewards",
    "ENV_ID": "registration", "register": "registration",
}

__all__ = ["ENV_ID", "HuntCore", "HuntEnv", "HuntParallelEnv", "HuntVectorEnv", "ObsSpec",
           "RewardWeights", "agent_names", "build_config", "parallel_env", "register",
           "resolve_learners"]

_register_if_installed()


def __getattr__(name: str):
    if name in _LAZY:
        module = importlib.import_module(f".{_LAZY[name]}", __name__)
        return getattr(module, name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
