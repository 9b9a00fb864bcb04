"""Registration of ``baitball/Hunt-v0`` (and its vector entry point) with Gymnasium.

``import baitball.envs`` registers the id when Gymnasium is installed (it imports
Gymnasium then, not PettingZoo nor the engine), so ``import baitball.envs`` followed by
``gymnasium.make("baitball/Hunt-v0")`` works. ``import baitball`` registers nothing and
installs no import hook. Gymnasium 1.x no longer loads plugin entry points; a process
that imported only Gymnasium names the module in the id instead, as Gymnasium allows:
``gymnasium.make("baitball.envs:baitball/Hunt-v0")`` imports ``baitball.envs`` first.
"""

from __future__ import annotations

ENV_ID = "baitball/Hunt-v0"
ENTRY_POINT = "baitball.envs.gym_env:HuntEnv"
VECTOR_ENTRY_POINT = "baitball.envs.vector_env:HuntVectorEnv"
#: One id per learning task (docs/learning.md): the task's learners as one agent, its
#: rewards and its actions and observations (the learners' convention). The entry
#: points are named, not imported: the tasks are defined with the learning stack
TASK_IDS = {"hunt": "baitball/HuntTask-v0", "evade": "baitball/EvadeTask-v0",
            "duel": "baitball/DuelTask-v0"}


def register() -> None:
    """Register ``baitball/Hunt-v0`` and the tasks' ids (and their vector entry
    points); idempotent."""
    import gymnasium

    if ENV_ID not in gymnasium.registry:
        gymnasium.register(id=ENV_ID, entry_point=ENTRY_POINT,
                           vector_entry_point=VECTOR_ENTRY_POINT)
    for task, env_id in TASK_IDS.items():
        if env_id not in gymnasium.registry:
            gymnasium.register(id=env_id, entry_point="baitball.learning.tasks:task_env",
                               vector_entry_point="baitball.learning.tasks:task_vector_env",
                               kwargs={"task": task})


def register_if_installed() -> bool:
    """:func:`register` when Gymnasium can be imported; whether the id is registered."""
    try:
        import gymnasium  # noqa: F401
    except ImportError:
        return False
    register()
    return True
