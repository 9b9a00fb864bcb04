"""A TorchRL environment over a :class:`~.team.TeamBatch`, laid out as TorchRL's VMAS one.

>>> from torchrl.envs.utils import check_env_specs
>>> from baitball.learning.torchrl_env import TeamEnv
>>> env = TeamEnv("evade", num_episodes=16)         # batch_size (16,), 16 prey a row
>>> check_env_specs(env)

The ``B`` episodes are the env's batch (``batch_size = (B,)``, one engine batch, never
a loop over copies) and the task's learners one group, ``"agents"`` (``A`` of them), so
that code written for :class:`torchrl.envs.libs.vmas.VmasEnv` (TorchRL's multi-agent
PPO tutorial, BenchMARL) runs on it (in TorchRL 0.15 ``env.action_spec`` is the whole
composite, its one key not being ``"action"``: read
``env.full_action_spec[env.action_key]``, as for VMAS):

=============================  ==============  ==========================================
key                            shape           what
=============================  ==============  ==========================================
``("agents", "observation")``  (B, A, D)       the scaled observations (:mod:`.team`)
``("agents", "mask")``         (B, A) bool     the learners in the game
``"state"``                    (B, S)          the centralised state (for MAPPO critics)
``("agents", "action")``       (B, A, 2)       in ``[-1, 1]``, scaled by ``v_max``
``("agents", "reward")``       (B, A, 1)
``"done"``, ``"terminated"``,  (B, 1) bool     the episode is over: all its learners out
``"truncated"``                                (``truncated``: at ``sim.t_max``)
=============================  ==============  ==========================================

A learner out of the game while its episode goes on is masked as :mod:`.team` says:
zero observation, reward 0, ``mask`` False (its action is ignored); a learner's update
should leave those entries out (``mask`` at the step's root). In the step that takes a
learner out, ``("next", "agents", "observation")`` is its last observation (what a value
bootstraps from after a truncation), not zeros, with ``mask`` already False; TorchRL
carries it to the next step's root, the zeros come from the step after.

**Resets.** An episode over stays over until reset, TorchRL's protocol: ``reset()``
starts ``B`` episodes, and a ``"_reset"`` mask (B, 1) (what a collector passes for the
done rows) restarts those rows only, with the next seeds of the batch's generator, the
others going on untouched (:meth:`.TeamBatch.restart`). ``set_seed(S)`` makes the next
full reset start episodes ``S .. S + B - 1``; every later one is drawn from a generator
seeded with ``S``, in the order the episodes end (as :class:`~.team.TeamBatch` draws
them), so that the same actions give the same episodes in both.

``finished`` holds the statistics of the last 10,000 episodes that ended (kills,
escapes, survivors, t_end, attacks, seed), oldest first; the caller may clear it.
"""

from __future__ import annotations

from collections import deque

import numpy as np
import torch
from tensordict import TensorDict, TensorDictBase
from torchrl.data import Bounded, Categorical, Composite, Unbounded
from torchrl.envs import EnvBase

from ..envs.observations import state_dim
from .team import TeamBatch

GROUP = "agents"


class TeamEnv(EnvBase):
    """The TorchRL environment of a task's learners (see the module docstring).

    Takes :class:`~.team.TeamBatch`'s arguments, and ``device`` (CPU only: the engine
    runs on NumPy).
    """

    batch_locked = True

    def __init__(self, task="hunt", num_episodes: int = 16, config=None, overrides=None,
                 rewards=None, obs=None, action="residual", *, device="cpu"):
        if torch.device(device).type != "cpu":
            raise ValueError(f"device: the engine runs on the CPU, got {device!r}")
        team = TeamBatch(task, num_episodes, config, overrides, rewards, obs, action,
                         auto_restart=False)
        super().__init__(device="cpu", batch_size=torch.Size([team.B]))
        self.team = team
        self.n_agents = team.A
        self.agent_names = list(team.core.names)
        self.group_map = {GROUP: self.agent_names}
        self.finished: deque = deque(maxlen=10_000)
        self._next_seed = None
        self._truncated = np.zeros(team.B, dtype=bool)
        self._make_specs()

    def _make_specs(self) -> None:
        def flag(shape):
            return Categorical(2, shape, dtype=torch.bool, device=cpu)

        B, A, D = self.team.B, self.team.A, self.team.obs_dim
        S = state_dim(self.team.cfg)
        f32, cpu = torch.float32, self.device
        self.full_observation_spec = Composite(
            {GROUP: Composite({"observation": Unbounded((B, A, D), dtype=f32, device=cpu),
                               "mask": flag((B, A))}, shape=(B, A), device=cpu),
             "state": Unbounded((B, S), dtype=f32, device=cpu)}, shape=(B,), device=cpu)
        self.full_action_spec = Composite(
            {GROUP: Composite({"action": Bounded(-1.0, 1.0, (B, A, 2), dtype=f32,
                                                 device=cpu)}, shape=(B, A), device=cpu)},
            shape=(B,), device=cpu)
        self.full_reward_spec = Composite(
            {GROUP: Composite({"reward": Unbounded((B, A, 1), dtype=f32, device=cpu)},
                              shape=(B, A), device=cpu)}, shape=(B,), device=cpu)
        self.full_done_spec = Composite(
            {k: flag((B, 1)) for k in ("done", "terminated", "truncated")},
            shape=(B,), device=cpu)

    # -- EnvBase --------------------------------------------------------------------
    def _set_seed(self, seed: int | None) -> None:
        self._next_seed = seed

    def _reset(self, tensordict: TensorDictBase | None = None, **kwargs) -> TensorDictBase:
        reset = None if tensordict is None else tensordict.get("_reset", None)
        rows = None if reset is None else np.flatnonzero(reset.reshape(-1).cpu().numpy())
        team = self.team
        if rows is None or len(rows) == team.B or team.core.st is None:
            obs = team.reset(self._next_seed)
            self._next_seed = None
            self._truncated[:] = False
        else:
            obs = team.restart(rows)
            self._truncated[rows] = False
        no = torch.zeros((team.B, 1), dtype=torch.bool)
        return self._output(obs, team.alive, None, no, no)

    def _step(self, tensordict: TensorDictBase) -> TensorDictBase:
        action = tensordict.get((GROUP, "action")).detach().cpu().numpy()
        r = self.team.step(action)
        self.finished.extend(r.finished)
        # a learner's last observation where it left, not the masked zeros
        obs = np.where(r.ended[..., None], r.final_obs, r.obs)
        over = ~r.alive.any(axis=1)
        self._truncated |= r.truncated.any(axis=1)
        done = torch.from_numpy(over[:, None].copy())
        truncated = torch.from_numpy((over & self._truncated)[:, None])
        return self._output(obs, r.alive, r.reward, done, truncated)

    def _output(self, obs, alive, reward, done, truncated) -> TensorDict:
        team = self.team
        agents = {"observation": torch.from_numpy(np.ascontiguousarray(obs, np.float32)),
                  "mask": torch.from_numpy(np.ascontiguousarray(alive, bool))}
        if reward is not None:
            agents["reward"] = torch.from_numpy(
                np.asarray(reward, dtype=np.float32)[..., None].copy())
        return TensorDict(
            {GROUP: TensorDict(agents, batch_size=(team.B, team.A)),
             "state": torch.from_numpy(team.state()),
             "done": done, "terminated": done & ~truncated, "truncated": truncated},
            batch_size=self.batch_size, device=self.device)
