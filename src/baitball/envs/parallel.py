"""The PettingZoo ``ParallelEnv`` of the hunt.

>>> from baitball.envs import parallel_env
>>> env = parallel_env(learners="predators", sim__mode="point-mass")
>>> obs, infos = env.reset(seed=0)
>>> actions = {a: infos[a]["builtin_action"] for a in env.agents}   # the paper's policy
>>> obs, rewards, terminations, truncations, infos = env.step(actions)

The agents (``possible_agents``) are the learners; every other vehicle follows its
MODEL.md behaviour. See ``docs/envs.md`` for observations, actions, rewards and ends.
"""

from __future__ import annotations

import gymnasium
import numpy as np
from pettingzoo import ParallelEnv

from .core import REASONS, as_actions, check_seed, make_core, new_generator, next_episode_seed
from .render import Rendering
from .observations import ObsSpec, state_bounds


class HuntParallelEnv(Rendering, ParallelEnv):
    """PettingZoo parallel environment: learners against the paper's policies.

    Parameters
    ----------
    config : None, Config, path or mapping
        The configuration (see :func:`baitball.envs.core.build_config`).
    learners : str or list of str
        ``"predators"`` (default), ``"prey"``, ``"all"``, an agent name or a list of
        names (``predator_0...``, ``prey_0...``).
    preset : str
        Preset under a path or mapping config (default ``paper``).
    action_mode : {"velocity", "unicycle", "residual", "absolute"}
        Desired velocity [m/s] through the reference and controller layers (default),
        or raw unicycle inputs ``(u1, u2)`` (``sim.mode = unicycle``).
    k_prey, k_predators : int
        Neighbours listed in each observation.
    k_obstacles : int, optional
        Nearest obstacle surfaces listed in each observation (default: 3 when the world
        has obstacles, none otherwise).
    obs_radius : float, optional
        One sensing range for every observation, obstacles included (default: the
        model's radii).
    rewards : mapping, optional
        Reward weights over the defaults (``capture``, ``team_capture``, ``closing``,
        ``survival``, ``food``, ``death``, ``escape``).
    render_mode : {None, "human", "rgb_array"}
    **overrides
        Configuration overrides ``section__key=value`` (``prey__count=4``).
    """

    metadata = {"name": "baitball_hunt_v0", "render_modes": ["human", "rgb_array"], "render_fps": 10,
                "is_parallelizable": True}

    def __init__(self, config=None, learners="predators", *, preset: str = "paper",
                 action_mode: str = "velocity", k_prey: int = 4, k_predators: int = 3,
                 k_obstacles: int | None = None, obs_radius: float | None = None,
                 rewards=None, render_mode: str | None = None, **overrides):
        self._check_render_mode(render_mode)
        self.core = make_core(config, learners, preset, action_mode,
                              ObsSpec(k_prey, k_predators, obs_radius, k_obstacles), rewards,
                              overrides)
        self.cfg = cfg = self.core.cfg
        self.render_mode = render_mode
        self.possible_agents = list(self.core.names)
        self.agents: list[str] = []
        self._index = {a: i for i, a in enumerate(self.possible_agents)}
        low, high = self.core.obs_bounds()
        a_low, a_high = self.core.action_bounds()
        self._obs_spaces = {a: gymnasium.spaces.Box(low[i], high[i], dtype=np.float32)
                            for a, i in self._index.items()}
        self._act_spaces = {a: gymnasium.spaces.Box(a_low[i], a_high[i], dtype=np.float64)
                            for a, i in self._index.items()}
        s_low, s_high = state_bounds(cfg)
        self.state_space = gymnasium.spaces.Box(s_low, s_high, dtype=np.float32)
        self.np_random: np.random.Generator | None = None

    # -- spaces (the same object every call, as PettingZoo requires) -----------------
    def observation_space(self, agent: str) -> gymnasium.spaces.Box:
        return self._obs_spaces[agent]

    def action_space(self, agent: str) -> gymnasium.spaces.Box:
        return self._act_spaces[agent]

    @property
    def observation_layout(self) -> dict[str, slice]:
        """Slices of the observation blocks (see ``baitball.envs.observations``)."""
        return self.core.obs_spec.layout()

    # -- episodes ---------------------------------------------------------------------
    def reset(self, seed: int | None = None, options: dict | None = None):
        """Start an episode.

        ``reset(seed=S)`` plays the episode of ``baitball run --seed S`` (engine seed
        ``S``) and seeds the environment's own generator with ``S``; ``reset()`` draws
        the next episode seed from that generator (from OS entropy if never seeded).
        ``options`` is accepted and unused.
        """
        if seed is not None:
            episode = check_seed(seed)
            self.np_random = new_generator(episode)
        else:
            if self.np_random is None:
                self.np_random = new_generator()
            episode = next_episode_seed(self.np_random)
        self.core.reset([episode])
        self.agents = list(self.possible_agents)
        self._render_human()
        return self._observations(self.agents), self._infos(self.agents, np.zeros(len(self._index), np.int8))

    def step(self, actions: dict):
        """Step every live agent; missing actions follow the built-in behaviour."""
        if not self.agents:
            return {}, {}, {}, {}, {}
        A = len(self.possible_agents)
        a = np.zeros((1, A, 2))
        given = np.zeros((1, A), dtype=bool)
        live = set(self.agents)
        for name, act in actions.items():
            if name not in self._index:
                raise ValueError(f"actions: unknown agent {name!r}")
            if name not in live or act is None:
                continue
            arr = as_actions(act, f"action of {name}")
            if arr.shape != (2,):
                raise ValueError(f"action of {name}: expected shape (2,), got {arr.shape}")
            i = self._index[name]
            a[0, i] = arr
            given[0, i] = True
        out = self.core.step(a, given)
        agents = self.agents
        obs = self._observations(agents)
        infos = self._infos(agents, out.reason[0])
        rewards = {n: float(out.rewards[0, self._index[n]]) for n in agents}
        terms = {n: bool(out.terminated[0, self._index[n]]) for n in agents}
        truncs = {n: bool(out.truncated[0, self._index[n]]) for n in agents}
        self.agents = [n for n in agents if not (terms[n] or truncs[n])]
        self._render_human()
        return obs, rewards, terms, truncs, infos

    def _observations(self, agents) -> dict:
        o = self.core.observe()[0]
        return {n: o[self._index[n]] for n in agents}

    def _infos(self, agents, reason) -> dict:
        v = self.core.builtin()[0]
        act = self.core.builtin_action()
        states = self.core.predator_states()[0]
        t = float(self.core.st.t[0])
        seed = int(self.core.seeds[0])
        infos = {}
        for n in agents:
            i = self._index[n]
            info = {"builtin_velocity": v[i].copy(), "t": t, "episode_seed": seed}
            if act is not None:
                info["builtin_action"] = act[0, i].copy()
            if states[i] >= 0:
                info["builtin_state"] = int(states[i])
            if reason[i]:
                info["reason"] = REASONS[reason[i]]
            infos[n] = info
        return infos

    def state(self) -> np.ndarray:
        """The global state (positions, headings, velocities, in play; time)."""
        return self.core.state()[0]

    def render(self):
        """An (H, W, 3) uint8 frame with ``render_mode="rgb_array"``; else None."""
        frames = self._frames([0])
        return None if frames is None else frames[0]

    def close(self) -> None:
        self._close_renderer()


def parallel_env(config=None, learners="predators", **options) -> HuntParallelEnv:
    """A :class:`HuntParallelEnv` (PettingZoo's ``parallel_env`` convention)."""
    return HuntParallelEnv(config, learners, **options)
