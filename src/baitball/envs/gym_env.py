"""The Gymnasium environment ``baitball/Hunt-v0``: one learner, or one team as one agent.

>>> import gymnasium, baitball.envs
>>> env = gymnasium.make("baitball/Hunt-v0", learners="predator_0", sim__mode="point-mass")
>>> obs, info = env.reset(seed=0)
>>> obs, reward, terminated, truncated, info = env.step(info["builtin_action"])

With one learner the observation and action are that agent's (``(D,)`` and ``(2,)``).
With a team (``learners="predators"``, the default, ``"prey"``, ``"all"`` or a list) the
observation is the members' observations side by side, each led by a ``present`` flag
(``(A * (D + 1),)``), the action is ``(A, 2)`` and the reward the sum over the members
in the game. A member that left (killed or escaped) shows zeros after its final
observation and follows its built-in behaviour. The episode terminates when no member
is left in the game, or when the hunt is resolved; it truncates at ``sim.t_max``.
"""

from __future__ import annotations

import gymnasium
import numpy as np

from .core import HuntCore, StepOut, as_actions, check_seed, make_core, next_episode_seed
from .render import Rendering
from .observations import ObsSpec


# -- the team view shared with the vector form -----------------------------------------

def team_spaces(core: HuntCore) -> tuple[gymnasium.spaces.Box, gymnasium.spaces.Box]:
    """(observation, action) spaces of one episode."""
    low, high = core.obs_bounds()
    a_low, a_high = core.action_bounds()
    if core.n_learners == 1:
        return (gymnasium.spaces.Box(low[0], high[0], dtype=np.float32),
                gymnasium.spaces.Box(a_low[0], a_high[0], dtype=np.float64))
    A = core.n_learners
    o_low = np.concatenate([np.zeros((A, 1), np.float32), low], axis=1)
    o_high = np.concatenate([np.ones((A, 1), np.float32), high], axis=1)
    return (gymnasium.spaces.Box(o_low.ravel(), o_high.ravel(), dtype=np.float32),
            gymnasium.spaces.Box(a_low, a_high, dtype=np.float64))


def team_observation(core: HuntCore, show: np.ndarray) -> np.ndarray:
    """(B, obs_len) float32; ``show`` (B, A) marks the members whose observation is shown."""
    o = core.observe()
    if core.n_learners == 1:
        return o[:, 0]
    o = np.where(show[..., None], o, np.float32(0.0))
    return np.concatenate([show[..., None].astype(np.float32), o], axis=-1).reshape(o.shape[0], -1)


def team_actions(core: HuntCore, action, B: int) -> np.ndarray:
    """Actions of ``B`` episodes as (B, A, 2)."""
    a = as_actions(action)
    want = (B, core.n_learners, 2) if core.n_learners > 1 else (B, 2)
    if a.shape != want[1:] and a.shape != want:
        raise ValueError(f"action: expected shape {want[1:] if B == 1 else want}, got {a.shape}")
    return a.reshape(B, core.n_learners, 2)


def team_result(core: HuntCore, out: StepOut):
    """(reward, terminated, truncated, show) of each episode after a core step."""
    gone = ~core.in_game.any(axis=1)
    truncated = gone & out.truncated.any(axis=1)
    terminated = gone & ~truncated
    show = core.in_game | (out.reason != 0)
    return out.rewards.sum(axis=1), terminated, truncated, show


def team_info(core: HuntCore, show: np.ndarray) -> dict[str, np.ndarray]:
    """Per-episode info arrays (B, ...): the built-in actions and bookkeeping."""
    v, act = core.builtin(), core.builtin_action()
    single = core.n_learners == 1
    info = {"builtin_velocity": v[:, 0] if single else v,
            "present": show.copy(), "builtin_state": core.predator_states(),
            "episode_seed": core.seeds.copy(), "t": core.st.t.copy()}
    if act is not None:
        info["builtin_action"] = act[:, 0] if single else act
    return info


class HuntEnv(Rendering, gymnasium.Env):
    """Gymnasium environment of the hunt (see the module docstring).

    Takes the arguments of :class:`~baitball.envs.parallel.HuntParallelEnv`.
    ``reset(seed=S)`` plays the episode of ``baitball run --seed S``; ``reset()`` draws
    the next episode seed from ``np_random``.
    """

    metadata = {"render_modes": ["human", "rgb_array"], "render_fps": 10}

    def __init__(self, config=None, learners="predators", *, preset: str = "paper",
                 action_mode: str = "velocity", k_prey: int = 4, k_predators: int = 3,
                 k_obstacles: int | None = None, obs_radius: float | None = None,
                 rewards=None, render_mode: str | None = None, **overrides):
        self._check_render_mode(render_mode)
        self.core = make_core(config, learners, preset, action_mode,
                              ObsSpec(k_prey, k_predators, obs_radius, k_obstacles), rewards,
                              overrides)
        self.cfg = self.core.cfg
        self.learners = list(self.core.names)
        self.render_mode = render_mode
        self.observation_space, self.action_space = team_spaces(self.core)
        self._ended = False

    def _out(self, show):
        info = {k: v[0] for k, v in team_info(self.core, show).items()}
        info["episode_seed"] = int(info["episode_seed"])
        info["t"] = float(info["t"])
        return team_observation(self.core, show)[0], info

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        if seed is not None:
            seed = check_seed(seed)
        super().reset(seed=seed)
        episode = seed if seed is not None else next_episode_seed(self.np_random)
        self.core.reset([episode])
        self._ended = False
        self._render_human()
        return self._out(self.core.in_game)

    def step(self, action):
        """One step; after the episode ended (``terminated`` or ``truncated`` returned
        true) a step is refused with a RuntimeError until :meth:`reset`, as Gymnasium's
        contract leaves it undefined: no result of a finished episode is made up."""
        if self.core.st is None:
            raise RuntimeError("step() before reset()")
        if self._ended:
            raise RuntimeError("step() after the episode ended (terminated or truncated): "
                               "call reset() first")
        a = team_actions(self.core, action, 1)
        out = self.core.step(a, np.ones_like(self.core.in_game))
        reward, terminated, truncated, show = team_result(self.core, out)
        obs, info = self._out(show)
        self._ended = bool(terminated[0] or truncated[0])
        self._render_human()
        return obs, float(reward[0]), bool(terminated[0]), bool(truncated[0]), info

    def render(self):
        """An (H, W, 3) uint8 frame with ``render_mode="rgb_array"``; else None."""
        frames = self._frames([0])
        return None if frames is None else frames[0]

    def close(self) -> None:
        self._close_renderer()
