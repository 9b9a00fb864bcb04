"""A stable-baselines3 ``VecEnv`` over a :class:`~.team.TeamBatch`: parameter sharing.

>>> from stable_baselines3 import PPO
>>> from baitball.learning.sb3 import TeamVecEnv
>>> env = TeamVecEnv("evade", num_episodes=16)        # 16 episodes x 16 prey = 256 entries
>>> model = PPO("MlpPolicy", env, n_steps=64, seed=0).learn(50_000)

Each learning agent of each episode is one entry of the vector (``num_envs = B * A``),
entry ``b * A + a`` being agent ``a`` of episode ``b``. The episodes run as one engine
batch, so a step is one vectorised engine step, never a loop over copies of single
episodes. An agent out of the game is masked as :mod:`.team` says: its entry shows
zeros, earns 0 and is done at every step, and ``infos[i]["alive"]`` is False;
``infos[i]["state"]`` is the centralised state of its episode (one array per episode,
shared by its entries: for a centralised critic). The step
that ends an agent's episode puts its last observation under ``terminal_observation``,
``TimeLimit.truncated`` when the episode reached ``sim.t_max``, ``episode`` (return
``r`` and length ``l``, as SB3's ``Monitor`` writes it, so the learner's logs show the
agents' returns), and, once the whole episode has ended, ``episode_stats`` (kills,
escapes, survivors, t_end, attacks, seed). ``seed(S)`` makes the next ``reset()`` start
episodes ``S .. S + B - 1``.
"""

from __future__ import annotations

import numpy as np
from gymnasium import spaces
from stable_baselines3.common.vec_env import VecEnv

from .team import TeamBatch


def team_spaces(team: TeamBatch) -> tuple[spaces.Box, spaces.Box]:
    """One entry's (observation, action) spaces."""
    D = team.obs_dim
    return (spaces.Box(-np.inf, np.inf, (D,), dtype=np.float32),
            spaces.Box(-1.0, 1.0, (2,), dtype=np.float32))


class TeamVecEnv(VecEnv):
    """The SB3 vector of a task's learning agents (see the module docstring).

    Takes :class:`~.team.TeamBatch`'s arguments.
    """

    def __init__(self, task="hunt", num_episodes: int = 16, config=None, overrides=None,
                 rewards=None, obs=None, action="residual"):
        self.team = TeamBatch(task, num_episodes, config, overrides, rewards, obs, action)
        self.render_mode = None
        obs_space, act_space = team_spaces(self.team)
        super().__init__(self.team.B * self.team.A, obs_space, act_space)
        self._actions = None
        self._next_seed = None

    # -- VecEnv -----------------------------------------------------------------------
    def seed(self, seed: int | None = None):
        self._next_seed = seed
        return [None if seed is None else seed + b for b in range(self.team.B)
                for _ in range(self.team.A)]

    def reset(self):
        obs = self.team.reset(self._next_seed)
        self._next_seed = None
        self._reset_seeds()
        self._reset_options()
        return obs.reshape(self.num_envs, -1)

    def step_async(self, actions: np.ndarray) -> None:
        self._actions = np.asarray(actions).reshape(self.team.B, self.team.A, 2)

    def step_wait(self):
        r = self.team.step(self._actions)
        n = self.num_envs
        alive = r.alive.reshape(n)
        state = self.team.state()
        A = self.team.A
        infos = [{"alive": bool(a), "state": state[i // A]} for i, a in enumerate(alive)]
        for b, a in zip(*np.nonzero(r.ended)):
            info = infos[b * self.team.A + a]
            info["terminal_observation"] = r.final_obs[b, a]
            info["TimeLimit.truncated"] = bool(r.truncated[b, a])
            info["episode"] = {"r": float(r.episode_return[b, a]),
                               "l": int(r.episode_length[b, a]), "t": 0.0}
        for b, stats in zip(r.finished_rows, r.finished):
            for a in range(self.team.A):
                infos[b * self.team.A + a]["episode_stats"] = stats
        return (r.obs.reshape(n, -1), r.reward.reshape(n).astype(np.float32),
                r.done.reshape(n), infos)

    def close(self) -> None:
        pass

    def get_attr(self, attr_name, indices=None):
        return [getattr(self, attr_name)] * len(list(self._get_indices(indices)))

    def set_attr(self, attr_name, value, indices=None) -> None:
        setattr(self, attr_name, value)

    def env_method(self, method_name, *method_args, indices=None, **method_kwargs):
        """``method_name`` of the one :class:`~.team.TeamBatch` under every entry, called
        once (the entries share it), its result given to each entry of ``indices``."""
        result = getattr(self.team, method_name)(*method_args, **method_kwargs)
        return [result] * len(list(self._get_indices(indices)))

    def env_is_wrapped(self, wrapper_class, indices=None):
        return [False] * len(list(self._get_indices(indices)))
