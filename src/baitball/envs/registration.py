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


def register() -> None:
    """Register ``baitball/Hunt-v0`` (and its vector entry point); idempotent."""
    import gymnasium

    if ENV_ID not in gymnasium.registry:
        gymnasium.register(id=ENV_ID, entry_point=ENTRY_POINT,
                           vector_entry_point=VECTOR_ENTRY_POINT)


def register_if_installed() -> bool:
    """:func:`register` when Gymnasium can be imported; whether the id is registered."""
    try:
        import gymnasium  # noqa: F401
    except ImportError:
        return False
    register()
    return True
