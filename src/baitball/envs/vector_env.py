"""The vector form of ``baitball/Hunt-v0``: ``num_envs`` episodes on one engine batch.

>>> import gymnasium, baitball.envs
>>> envs = gymnasium.make_vec("baitball/Hunt-v0", num_envs=8, sim__mode="point-mass")
>>> obs, infos = envs.reset(seed=0)            # episodes 0..7
>>> obs, rewards, terminations, truncations, infos = envs.step(infos["builtin_action"])

The episodes share one engine, so a step is one vectorised engine step over the batch
axis (no per-episode Python loop in the physics). Autoreset follows Gymnasium's
default, ``AutoresetMode.NEXT_STEP``: the step after an episode ends restarts it,
ignores its action and returns the new episode's first observation with reward 0 and
both flags False. ``reset(seed=S)`` starts episodes ``S, S+1, ..., S+num_envs-1`` (as
``SyncVectorEnv`` seeds its sub-environments) and seeds ``np_random`` with ``S``; every
later episode seed (``reset()``, autoresets, in episode order) is drawn from
``np_random``. Each episode is the ``baitball run`` episode of its seed, bit for bit,
when the learners follow ``infos["builtin_action"]``.
"""

from __future__ import annotations

import numpy as np
from gymnasium.vector import AutoresetMode, VectorEnv
from gymnasium.vector.utils import batch_space

from .core import check_seed, make_core, new_generator, next_episode_seed
from .observations import ObsSpec
from .render import Rendering
from .gym_env import team_actions, team_info, team_observation, team_result, team_spaces


class HuntVectorEnv(Rendering, VectorEnv):
    """``num_envs`` hunts in one engine batch (see the module docstring).

    Takes the arguments of :class:`~baitball.envs.gym_env.HuntEnv` and ``num_envs``.
    """

    metadata = {"render_modes": ["human", "rgb_array"], "render_fps": 10,
                "autoreset_mode": AutoresetMode.NEXT_STEP}

    def __init__(self, num_envs: int = 1, config=None, learners="predators", *,
                 preset: str = "paper", action_mode: str = "velocity", k_prey: int = 4,
                 k_predators: int = 3, k_obstacles: int | None = None,
                 obs_radius: float | None = None, rewards=None,
                 render_mode: str | None = None, **overrides):
        if isinstance(num_envs, bool) or not isinstance(num_envs, (int, np.integer)) or num_envs < 1:
            raise ValueError(f"num_envs: must be an integer >= 1, got {num_envs!r}")
        self._check_render_mode(render_mode)
        self.core = make_core(config, learners, preset, action_mode,
                              ObsSpec(k_prey, k_predators, obs_radius, k_obstacles), rewards,
                              overrides)
        self.core.check_batch(int(num_envs))
        self.cfg = self.core.cfg
        self.learners = list(self.core.names)
        self.num_envs = int(num_envs)
        self.render_mode = render_mode
        self.single_observation_space, self.single_action_space = team_spaces(self.core)
        self.observation_space = batch_space(self.single_observation_space, self.num_envs)
        self.action_space = batch_space(self.single_action_space, self.num_envs)
        self._autoreset = np.zeros(self.num_envs, dtype=bool)

    def _infos(self, show) -> dict:
        info = team_info(self.core, show)
        for key in list(info):
            info[f"_{key}"] = np.ones(self.num_envs, dtype=bool)
        return info

    def reset(self, *, seed=None, options: dict | None = None):
        """Start every episode (see the module docstring for the seeds).

        ``seed`` is None, an int ``S`` or a list of ``num_envs`` episode seeds.
        """
        if options and "reset_mask" in options:
            raise ValueError("options.reset_mask: not supported (episodes autoreset on the "
                             "next step)")
        if isinstance(seed, (list, tuple, np.ndarray)):
            seeds = [check_seed(s) for s in seed]
            if len(seeds) != self.num_envs:
                raise ValueError(f"seed: expected {self.num_envs} seeds, got {len(seeds)}")
            self.np_random = new_generator(seeds)
        elif seed is not None:
            s = check_seed(seed)
            super().reset(seed=s)
            seeds = [s + i for i in range(self.num_envs)]
        else:
            seeds = [next_episode_seed(self.np_random) for _ in range(self.num_envs)]
        self.core.reset(seeds)
        self._autoreset[:] = False
        self._render_human()
        return team_observation(self.core, self.core.in_game), self._infos(self.core.in_game)

    def step(self, actions):
        if self.core.st is None:
            raise RuntimeError("step() before reset()")
        a = team_actions(self.core, actions, self.num_envs)
        rows = np.nonzero(self._autoreset)[0]
        seeds = [next_episode_seed(self.np_random) for _ in rows]
        given = np.broadcast_to(~self._autoreset[:, None], self.core.in_game.shape)
        out = self.core.step(a, given, rows, seeds)
        reward, terminated, truncated, show = team_result(self.core, out)
        self._autoreset = terminated | truncated
        self._render_human()
        return (team_observation(self.core, show), reward, terminated, truncated,
                self._infos(show))

    def render(self):
        """A tuple of (H, W, 3) uint8 frames, one per episode."""
        frames = self._frames(range(self.num_envs))
        return None if frames is None else tuple(frames)

    def close_extras(self, **kwargs) -> None:
        self._close_renderer()
