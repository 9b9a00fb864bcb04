"""``hunt``, ``evade`` and ``duel`` as BenchMARL tasks, on :class:`~.torchrl_env.TeamEnv`.

>>> from benchmarl.algorithms import MappoConfig
>>> from benchmarl.experiment import Experiment
>>> from benchmarl.models.mlp import MlpConfig
>>> from baitball.learning.benchmarl_tasks import BaitballTask, experiment_config
>>> exp = Experiment(task=BaitballTask.HUNT.get_task(), algorithm_config=MappoConfig.get_from_yaml(),
...                  model_config=MlpConfig.get_from_yaml(), seed=0,
...                  critic_model_config=MlpConfig.get_from_yaml(),
...                  config=experiment_config("out/bm", frames=200_000, episodes=32))
>>> exp.run()

BenchMARL (Bettini et al. 2024) runs its algorithms (MAPPO, IPPO, MASAC, ...) on any
TorchRL environment its :class:`~benchmarl.environments.TaskClass` describes. Here the
environment is :class:`~.torchrl_env.TeamEnv` with a group per team (``"predators"``
for ``hunt``, ``"prey"`` for ``evade``, both for ``duel``, where each team learns a policy
of its own), its ``B`` episodes BenchMARL's ``num_envs``. The policy's input is each
learner's scaled observation (``(g, "observation")``), the centralised critics' the
episode's ``state``; the action is in ``[-1, 1]^2`` as in every interface
(:mod:`.team`). BenchMARL knows nothing of the alive ``mask``: a learner out of the game
shows zeros, earns 0 and its actions are ignored, and BenchMARL's update counts those
steps as steps (the mask is in the data, for a loss that would use it).

A task's configuration (``get_task(config)``) holds ``action`` (the task's by default),
``overrides`` (dotted configuration keys over the ``paper`` preset) and ``rewards``
(over the task's weights). :func:`actor` takes a trained experiment's policy for one
team out as a function of observations, so ``baitball evaluate``'s machinery flies it
against the paper's (:func:`evaluate_experiment`); ``scripts/benchmarl_table.py`` makes
the table of docs/learning.md.

BenchMARL 1.5.2 runs on TorchRL 0.10-0.11; it is installed without its own requirements
(they ask for torchvision, which it never imports).
"""

from __future__ import annotations

import copy
from pathlib import Path

import numpy as np
import torch
from benchmarl.environments.common import Task, TaskClass
from benchmarl.experiment import ExperimentConfig
from tensordict import TensorDict
from torchrl.data import Composite

from ..envs.core import build_config
from .tasks import get_task
from .torchrl_env import TeamEnv

#: What a task's configuration may hold (module docstring)
CONFIG_KEYS = ("action", "overrides", "rewards")
#: BenchMARL's algorithms, by the names its configurations have
ALGORITHMS = ("mappo", "ippo", "masac")


class BaitballTaskClass(TaskClass):
    """A baitball task for BenchMARL (module docstring)."""

    def __init__(self, name: str, config: dict | None):
        config = dict(config or {})
        unknown = set(config) - set(CONFIG_KEYS)
        if unknown:
            raise ValueError(f"{sorted(unknown)[0]}: not a baitball task setting (known: "
                             f"{', '.join(CONFIG_KEYS)})")
        super().__init__(name, config)
        self.task = get_task(name.lower())
        self.cfg = build_config(None, config.get("overrides"))

    def get_env_fun(self, num_envs, continuous_actions, seed, device):
        config = copy.deepcopy(self.config)

        def make() -> TeamEnv:
            env = TeamEnv(self.task.name, num_envs, overrides=config.get("overrides"),
                          rewards=config.get("rewards"),
                          action=config.get("action", self.task.action), device=device)
            if seed is not None:
                env.set_seed(seed)
            return env

        return make

    def supports_continuous_actions(self) -> bool:
        return True

    def supports_discrete_actions(self) -> bool:
        return False

    def max_steps(self, env) -> int:
        return int(round(self.cfg.sim.t_max / self.cfg.sim.dt))

    def has_render(self, env) -> bool:
        return False

    def group_map(self, env) -> dict:
        return env.group_map

    def observation_spec(self, env):
        spec = env.full_observation_spec_unbatched.clone()
        del spec["state"]
        for group in env.group_map:
            del spec[(group, "mask")]
        return spec

    def info_spec(self, env):
        return None

    def state_spec(self, env):
        return Composite({"state": env.full_observation_spec_unbatched["state"].clone()})

    def action_spec(self, env):
        return env.full_action_spec_unbatched

    def action_mask_spec(self, env):
        return None

    @staticmethod
    def env_name() -> str:
        return "baitball"


class BaitballTask(Task):
    """The baitball tasks, as BenchMARL enumerates an environment's tasks."""

    HUNT = None
    EVADE = None
    DUEL = None

    @staticmethod
    def associated_class():
        return BaitballTaskClass

    def get_task(self, config: dict | None = None) -> BaitballTaskClass:
        """The task with ``config`` (module docstring); no YAML file is read."""
        return BaitballTaskClass(self.name, config or {})


def experiment_config(out, *, frames: int, episodes: int = 32, steps_per_batch: int = 64,
                      evaluation: bool = False, **settings) -> ExperimentConfig:
    """BenchMARL's default experiment configuration, on the CPU, writing into ``out``:
    ``frames`` frames in all, batches of ``steps_per_batch`` steps of ``episodes``
    episodes, no loggers, no checkpoints, BenchMARL's own evaluations off unless
    ``evaluation``; ``settings`` set any other field of
    :class:`~benchmarl.experiment.ExperimentConfig`."""
    cfg = ExperimentConfig.get_from_yaml()
    batch = episodes * steps_per_batch
    Path(out).mkdir(parents=True, exist_ok=True)
    for key, value in {
            "sampling_device": "cpu", "train_device": "cpu", "buffer_device": "cpu",
            "max_n_frames": int(frames), "max_n_iters": None,
            "on_policy_collected_frames_per_batch": batch,
            "on_policy_n_envs_per_worker": episodes,
            "on_policy_minibatch_size": min(cfg.on_policy_minibatch_size, batch),
            "off_policy_collected_frames_per_batch": batch,
            "off_policy_n_envs_per_worker": episodes,
            "off_policy_train_batch_size": min(cfg.off_policy_train_batch_size, batch),
            "off_policy_init_random_frames": 0,
            "evaluation": bool(evaluation), "render": False, "loggers": [],
            "create_json": False, "save_folder": str(out), "checkpoint_interval": 0,
            "checkpoint_at_end": False, **settings}.items():
        if not hasattr(cfg, key):
            raise ValueError(f"{key}: not a BenchMARL experiment setting")
        setattr(cfg, key, value)
    return cfg


def actor(experiment, group: str):
    """``act(obs)``: the deterministic actions (n, 2) of ``group``'s trained policy for
    (n, D) observations, episode by episode, each episode's learners of the group
    together (as :class:`~.team.Pilot` orders them)."""
    from torchrl.envs.utils import ExplorationType, set_exploration_type

    policy = experiment.group_policies[group]
    A = len(experiment.group_map[group])

    def act(obs: np.ndarray) -> np.ndarray:
        o = torch.as_tensor(obs, dtype=torch.float32).reshape(-1, A, obs.shape[-1])
        td = TensorDict({group: TensorDict({"observation": o}, batch_size=o.shape[:2])},
                        batch_size=o.shape[:1])
        with torch.no_grad(), set_exploration_type(ExplorationType.DETERMINISTIC):
            out = policy(td)
        return out[group, "action"].reshape(-1, 2).numpy().astype(float)

    return act
