"""Learning on the engine's batch: tasks, batched learner interfaces, training.

Needs the ``[rl]`` extra (torch on the CPU, stable-baselines3, TorchRL, TensorBoard)
for everything but :mod:`.tasks` and :mod:`.team`. See ``docs/learning.md``.

- :mod:`.tasks`: ``hunt``, ``evade`` and ``duel``, and their rewards;
- :mod:`.team`: :class:`~.team.TeamBatch` (each learning agent of each episode one
  entry) and :class:`~.team.Pilot` (a policy inside the engine's loop);
- :mod:`.sb3`, :mod:`.torchrl_env`: the stable-baselines3 ``VecEnv`` and the TorchRL
  ``EnvBase`` over a TeamBatch;
- :mod:`.policy`: the policy file; :mod:`.train` and :mod:`.evaluate`: ``baitball
  train`` and ``baitball evaluate``.
"""

from __future__ import annotations

from ..errors import UsageError

#: What the ``[rl]`` extra brings
RL_MODULES = ("torch", "stable_baselines3", "torchrl", "tensordict", "tensorboard")


def require_rl() -> None:
    """Refuse in one line when a module of the ``[rl]`` extra is missing."""
    import importlib.util
    missing = [m for m in RL_MODULES if importlib.util.find_spec(m) is None]
    if missing:
        raise UsageError(f"learning needs the rl extra ({', '.join(missing)} not "
                         "installed): pip install 'baitball[rl]'")
