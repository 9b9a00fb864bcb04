"""A TorchRL environment over a :class:`~.team.TeamBatch`, laid out as TorchRL's VMAS one.

>>> from torchrl.envs.utils import check_env_specs
>>> from baitball.learning.torchrl_env import TeamEnv
>>> env = TeamEnv("duel", num_episodes=16)   # batch_size (16,); groups prey and predators
>>> check_env_specs(env)

The ``B`` episodes are the env's batch (``batch_size = (B,)``, one engine batch, never
a loop over copies). The learners are grouped as TorchRL's multi-agent envs group them
(``group_map``): by default a group per team, ``"prey"`` and ``"predators"`` (``hunt``
has the second, ``evade`` the first, ``duel`` both), so that BenchMARL gives each team its
own policy and critic (:mod:`.benchmarl`); ``groups="one"`` puts every learner in one
group ``"agents"``, the layout of one policy shared by all (``duel`` under
:mod:`.torchrl_ppo`). Code written for :class:`torchrl.envs.libs.vmas.VmasEnv` runs on
either; read ``env.full_action_spec[key]`` for a group's action spec, as for VMAS. For a
group ``g`` of ``n`` learners:

=============================  ==============  ==========================================
key                            shape           what
=============================  ==============  ==========================================
``(g, "observation")``         (B, n, D)       the scaled observations (:mod:`.team`)
``(g, "mask")``                (B, n) bool     the learners in the game
``"state"``                    (B, S)          the centralised state (for MAPPO critics)
``(g, "action")``              (B, n, 2)       in ``[-1, 1]``, scaled by ``v_max``
``(g, "reward")``              (B, n, 1)
``"done"``, ``"terminated"``,  (B, 1) bool     the episode is over: all its learners out
``"truncated"``                                (``truncated``: at ``sim.t_max``)
=============================  ==============  ==========================================

A learner out of the game while its episode goes on is masked as :mod:`.team` says:
zero observation, reward 0, ``mask`` False (its action is ignored); a learner's update
should leave those entries out (``mask`` at the step's root). In the step that takes a
learner out, ``("next", g, "observation")`` is its last observation (what a value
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

#: The one group of ``groups="one"``
GROUP = "agents"
#: How the learners are grouped: a group per team, or all in one
GROUPINGS = ("team", "one")


def learner_groups(team: TeamBatch, groups: str = "team") -> dict:
    """``{group: learner indices}`` of ``team``'s learners (module docstring)."""
    if groups not in GROUPINGS:
        raise ValueError(f"groups: {groups!r} is not one of {', '.join(GROUPINGS)}")
    if groups == "one":
        return {GROUP: np.arange(team.A)}
    is_prey = np.asarray(team.core.is_prey)
    out = {"prey": np.flatnonzero(is_prey), "predators": np.flatnonzero(~is_prey)}
    return {g: idx for g, idx in out.items() if idx.size}


class TeamEnv(EnvBase):
    """The TorchRL environment of a task's learners (see the module docstring).

    Takes :class:`~.team.TeamBatch`'s arguments, ``groups`` (``"team"`` or ``"one"``,
    module docstring) and ``device`` (CPU only: the engine runs on NumPy).
    """

    batch_locked = True

    def __init__(self, task="hunt", num_episodes: int = 16, config=None, overrides=None,
                 rewards=None, obs=None, action="residual", *, groups="team",
                 device="cpu"):
        if torch.device(device).type != "cpu":
            raise ValueError(f"device: the engine runs on the CPU, got {device!r}")
        team = TeamBatch(task, num_episodes, config, overrides, rewards, obs, action,
                         auto_restart=False)
        super().__init__(device="cpu", batch_size=torch.Size([team.B]))
        self.team = team
        self.n_agents = team.A
        self.agent_names = list(team.core.names)
        self.groups = learner_groups(team, groups)
        self.group_map = {g: [self.agent_names[i] for i in idx]
                          for g, idx in self.groups.items()}
        self.finished: deque = deque(maxlen=10_000)
        self._next_seed = None
        self._truncated = np.zeros(team.B, dtype=bool)
        self._make_specs()

    def _make_specs(self) -> None:
        def flag(shape):
            return Categorical(2, shape, dtype=torch.bool, device=cpu)

        B, D = self.team.B, self.team.obs_dim
        S = state_dim(self.team.cfg)
        f32, cpu = torch.float32, self.device

        def per_group(make):
            return {g: Composite(make(len(idx)), shape=(B, len(idx)), device=cpu)
                    for g, idx in self.groups.items()}

        self.full_observation_spec = Composite(
            {**per_group(lambda n: {"observation": Unbounded((B, n, D), dtype=f32,
                                                             device=cpu),
                                    "mask": flag((B, n))}),
             "state": Unbounded((B, S), dtype=f32, device=cpu)}, shape=(B,), device=cpu)
        self.full_action_spec = Composite(
            per_group(lambda n: {"action": Bounded(-1.0, 1.0, (B, n, 2), dtype=f32,
                                                   device=cpu)}), shape=(B,), device=cpu)
        self.full_reward_spec = Composite(
            per_group(lambda n: {"reward": Unbounded((B, n, 1), dtype=f32, device=cpu)}),
            shape=(B,), device=cpu)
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
        action = np.zeros((self.team.B, self.team.A, 2), dtype=np.float32)
        for g, idx in self.groups.items():
            action[:, idx] = tensordict.get((g, "action")).detach().cpu().numpy()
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
        obs = np.asarray(obs, np.float32)
        out = {}
        for g, idx in self.groups.items():
            agents = {"observation": torch.from_numpy(np.ascontiguousarray(obs[:, idx])),
                      "mask": torch.from_numpy(np.ascontiguousarray(alive[:, idx], bool))}
            if reward is not None:
                agents["reward"] = torch.from_numpy(
                    np.asarray(reward[:, idx], dtype=np.float32)[..., None].copy())
            out[g] = TensorDict(agents, batch_size=(team.B, len(idx)))
        return TensorDict(
            {**out, "state": torch.from_numpy(team.state()),
             "done": done, "terminated": done & ~truncated, "truncated": truncated},
            batch_size=self.batch_size, device=self.device)
