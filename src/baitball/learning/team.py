"""A task's learning agents over the engine's batch: one entry per agent per episode.

:class:`TeamBatch` runs ``B`` episodes of a task on one :class:`~baitball.envs.core.HuntCore`
and shows each learning agent of each episode as one entry of a ``(B, A)`` grid, so one
policy (parameter sharing) acts for all ``B * A`` entries in one call. The SB3 and
TorchRL interfaces (:mod:`.sb3`, :mod:`.torchrl_env`) are thin views of it, and so is
:class:`Pilot`, which flies a policy inside ``baitball run`` and ``baitball evaluate``.

Conventions, shared by every view and by the environments (:mod:`baitball.envs`, with
``action_mode="residual"`` or ``"absolute"``; :data:`baitball.envs.core.LEARNER_MODES`),
defined once in :class:`~baitball.envs.core.HuntCore`:

- **Actions** are in ``[-1, 1]^2``, scaled by the agent's ``v_max``. ``residual`` (the
  default) adds them to the model's own desired velocity, so that a zero action flies
  the paper's behaviour and learning starts from it (residual policy learning);
  ``absolute`` takes them as the desired velocity. Either is fed through the same
  reference and tracking layers as the built-in behaviours, and held to ``v_max``.
- **Observations** are :func:`baitball.envs.observations.observe`'s, divided by a fixed
  scale (:func:`obs_scale`: metres by the arena's half side, speeds by the fastest
  ``v_max``), so that a policy sees values of order one and needs no running statistics.
- **Episodes.** An agent's episode ends when it is killed or escapes, when the hunt
  ends (resolved, or no prey left in play: a learned pod is not asked to fly home) or at
  ``sim.t_max`` (truncated). An agent out of the game is *masked*: its entry shows zeros,
  earns 0 and is marked done at every step (each of its steps is an episode of one step
  that no action changes), so that no action of it changes anything (SB3's PPO still
  counts its steps in its batch: docs/learning.md). An episode whose learners have all
  left restarts on the next step, with the next seed (or, with ``auto_restart=False``,
  waits until :meth:`TeamBatch.restart` restarts it).
- **Seeds.** ``reset(seed=S)`` starts episodes ``S, S+1, ..., S+B-1``; every later
  episode seed is drawn from a generator seeded with ``S``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..models.events import in_play
from ..engine import Actions
from ..envs.core import (LEARNER_MODES as ACTIONS, HuntCore, build_config, check_seed,
                         command, new_generator, next_episode_seed)
from ..envs.observations import ObsSpec, observe
from ..envs.rewards import RewardWeights
from .tasks import get_task, time_in_play

def check_action_mode(action: str) -> str:
    if action not in ACTIONS:
        raise ValueError(f"action: {action!r} is not one of {', '.join(ACTIONS)}")
    return action


@dataclass
class TeamStep:
    """What one :meth:`TeamBatch.step` returns, per entry ``(B, A)``.

    ``obs`` is the observation after the step (zeros for a masked entry, the first
    observation of the new episode for a restarted one); ``final_obs`` the last
    observation of the entries whose episode ended (``ended``) in the step;
    ``done`` = ``ended`` or masked; ``truncated`` the ended ones at ``t_max``;
    ``alive`` the entries in the game after the step; ``episode_return`` and
    ``episode_length`` the return and steps of the ended entries' episodes;
    ``finished`` the statistics of the episodes that ended, one dict per episode (keys
    :data:`~.tasks.STATS` and ``seed``), and ``finished_rows`` their rows.
    """

    obs: np.ndarray
    reward: np.ndarray
    done: np.ndarray
    ended: np.ndarray
    truncated: np.ndarray
    final_obs: np.ndarray
    alive: np.ndarray
    episode_return: np.ndarray
    episode_length: np.ndarray
    finished: list
    finished_rows: np.ndarray


class TeamBatch:
    """``num_episodes`` episodes of a task, its learners as a (B, A) grid of entries.

    Parameters
    ----------
    task : str or Task
        ``hunt``, ``evade`` or ``duel`` (:mod:`.tasks`).
    num_episodes : int
        ``B``, the episodes stepped together.
    config : None, Config, path or mapping
        As :func:`baitball.envs.core.build_config` (the ``paper`` preset by default).
    overrides : mapping, optional
        Dotted configuration keys, e.g. ``{"sim.mode": "point-mass"}``.
    rewards : mapping, optional
        Reward weights over the task's (:class:`~baitball.envs.rewards.RewardWeights`).
    obs : ObsSpec, optional
    action : {"residual", "absolute"}
        How an action becomes a desired velocity (module docstring).
    auto_restart : bool
        Restart an episode whose learners have all left on the next step (default);
        False: it stays over (its entries masked, its engine row under the built-in
        behaviour) until :meth:`restart`.
    """

    def __init__(self, task="hunt", num_episodes: int = 16, config=None,
                 overrides: dict | None = None, rewards: dict | None = None,
                 obs: ObsSpec | None = None, action: str = "residual",
                 auto_restart: bool = True):
        self.action = check_action_mode(action)
        if (isinstance(num_episodes, bool) or not isinstance(num_episodes, (int, np.integer))
                or num_episodes < 1):
            raise ValueError(f"num_episodes: must be an integer >= 1, got {num_episodes!r}")
        self.task = get_task(task)
        cfg = build_config(config, overrides)
        weights = RewardWeights.from_mapping({**self.task.rewards, **(rewards or {})})
        self.core = HuntCore(cfg, self.task.learners, self.action, obs, weights)
        self.cfg = cfg
        self.B, self.A = int(num_episodes), self.core.n_learners
        self.scale = self.core.scale
        self.v_max = self.core.v_max
        self.obs_dim = self.core.obs_spec.dim
        self.rng = new_generator(None)
        self.auto_restart = bool(auto_restart)
        self._restart = np.zeros(self.B, dtype=bool)
        self._ret = np.zeros((self.B, self.A))
        self._len = np.zeros((self.B, self.A), dtype=np.int64)

    # -- episodes ---------------------------------------------------------------------
    def reset(self, seed=None) -> np.ndarray:
        """Start ``B`` episodes (seeds: module docstring); the (B, A, D) observations."""
        if seed is not None:
            s = check_seed(seed)
            self.rng = new_generator(s)
            seeds = [s + i for i in range(self.B)]
        else:
            seeds = [next_episode_seed(self.rng) for _ in range(self.B)]
        self.core.reset(seeds)
        self._restart[:] = False
        self._ret[:] = 0.0
        self._len[:] = 0
        return self.observation()

    def restart(self, rows) -> np.ndarray:
        """Restart episodes ``rows`` now (not on the next step), with the generator's next
        seeds drawn in row order; the (B, A, D) observations."""
        rows = np.unique(np.asarray(rows, dtype=np.int64))
        seeds = [next_episode_seed(self.rng) for _ in rows]
        self.core.restart(rows, seeds)
        self._restart[rows] = False
        self._ret[rows] = 0.0
        self._len[rows] = 0
        return self.observation()

    def observation(self, o: np.ndarray | None = None) -> np.ndarray:
        """(B, A, D) float32 scaled observations (``o``, if already made), zeros for
        entries out of the game."""
        if o is None:
            o = self.core.observe()
        return np.where(self.core.in_game[..., None], o, np.float32(0.0))

    def state(self) -> np.ndarray:
        """(B, S) float32 centralised state (:func:`baitball.envs.observations.global_state`)."""
        return self.core.state()

    @property
    def alive(self) -> np.ndarray:
        """(B, A) entries in the game."""
        return self.core.in_game.copy()

    def velocity(self, action: np.ndarray) -> np.ndarray:
        """(B, A, 2) desired velocities of (B, A, 2) actions in ``[-1, 1]``."""
        a = np.asarray(action, dtype=float).reshape(self.B, self.A, 2)
        return command(a, self.core.builtin(), self.v_max, self.action)

    def builtin_action(self) -> np.ndarray:
        """(B, A, 2) actions that fly the model's own behaviour: zeros for ``residual``
        (exactly), the command over ``v_max`` for ``absolute`` (up to the clip)."""
        return self.core.builtin_action()

    def step(self, action) -> TeamStep:
        """Advance every episode one step with (B, A, 2) actions in ``[-1, 1]``."""
        core = self.core
        rows = np.nonzero(self._restart)[0]
        seeds = [next_episode_seed(self.rng) for _ in rows]
        was = core.in_game.copy()
        a = np.asarray(action, dtype=float).reshape(self.B, self.A, 2)
        out = core.step(a, was, rows, seeds)
        st = core.st
        # a hunt with no prey left in play is over for the learners
        over = ~in_play(st.alive, st.escaped).any(axis=1) & core.in_game.any(axis=1)
        core.in_game[over] = False
        ended = was & ~core.in_game
        truncated = ended & (out.reason == 4)
        reward = np.where(was, out.rewards, 0.0)
        self._ret += reward
        self._len += was
        o = core.observe()  # once: the last ones and the next ones
        final_obs = np.where(ended[..., None], o, np.float32(0.0))
        # a masked step, and the one that restarts its episode, is an episode of its own
        done = ~was | ~core.in_game
        # an episode over before the step (waiting for restart()) does not finish again
        fin_rows = np.nonzero(was.any(axis=1) & ~core.in_game.any(axis=1))[0]
        finished = [self.stats(b) for b in fin_rows]
        self._restart[:] = False
        self._restart[fin_rows] = self.auto_restart
        ep_return, ep_length = np.where(ended, self._ret, 0.0), np.where(ended, self._len, 0)
        self._ret[ended], self._len[ended] = 0.0, 0
        return TeamStep(self.observation(o), reward, done, ended, truncated, final_obs,
                        core.in_game.copy(), ep_return, ep_length, finished, fin_rows)

    def stats(self, b: int) -> dict:
        """Statistics of episode ``b`` as it stands (keys :data:`~.tasks.STATS`, ``seed``)."""
        st = self.core.st
        alive, escaped = st.alive[b], st.escaped[b]
        survivors, t = int(in_play(alive, escaped).sum()), float(st.t[b])
        exits = float(np.nansum(st.kill_time[b]) + np.nansum(st.escape_time[b]))
        return {"kills": int((~alive).sum()), "escapes": int(escaped.sum()),
                "survivors": survivors, "t_end": t, "attacks": int(st.attacks[b]),
                "in_play": time_in_play(exits, survivors, t, len(alive)),
                "seed": int(self.core.seeds[b])}


# -- a policy inside the engine's own loop -----------------------------------------

class Pilot:
    """Flies a policy for one team inside :func:`baitball.recorder.simulate`.

    ``pilot(st, dec)`` returns the :class:`~baitball.engine.Actions` that replace the
    desired velocities of the team's vehicles in play by the policy's actions on their
    observations (the same observations, scale and actions as :class:`TeamBatch`); the
    engine holds them to ``v_max``. Once no prey is in play, predators fly the model's
    RETURN home (the hunt is over for the learners, as in :class:`TeamBatch`).

    Parameters
    ----------
    cfg : Config
    team : {"prey", "predators", "all"}
    act : callable
        ``act(obs)`` maps (n, D) float32 observations to (n, 2) actions in ``[-1, 1]``.
    obs : ObsSpec, optional
    action : {"residual", "absolute"}
    """

    def __init__(self, cfg, team: str, act, obs: ObsSpec | None = None,
                 action: str = "residual"):
        self.action = check_action_mode(action)
        core = HuntCore(cfg, team, self.action, obs)
        self.cfg, self.act = cfg, act
        self.spec, self.vehicles = core.obs_spec, core.vehicles
        self.scale = core.scale
        self.v_max = core.v_max

    def __call__(self, st, dec) -> Actions:
        o = observe(self.cfg, self.spec, st, dec.memory, self.vehicles) / self.scale
        B, A, D = o.shape
        a = np.asarray(self.act(o.reshape(B * A, D)), dtype=float).reshape(B, A, 2)
        M = st.pos.shape[1]
        mask = np.zeros((B, M), dtype=bool)
        mask[:, self.vehicles] = True
        play = in_play(st.alive, st.escaped)
        mask[:, :st.n_prey] &= play
        # with no prey in play the hunt is over for a learned pod, as in TeamBatch: the
        # model's RETURN flies it home
        mask[:, st.n_prey:] &= play.any(axis=1)[:, None]
        velocity = np.zeros((B, M, 2))
        velocity[:, self.vehicles] = command(a, dec.v_cmd[:, self.vehicles], self.v_max,
                                             self.action)
        return Actions(mask, velocity=velocity)
