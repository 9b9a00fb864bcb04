"""Registration of ``baitball/Hunt-v0`` with Gymnasium, without importing Gymnasium.

``import baitball`` calls :func:`register_when_gymnasium_loads`: if Gymnasium is
already imported the id is registered at once; otherwise a one-shot import hook waits
for the first ``import gymnasium`` (by anyone) and registers the id as soon as that
import completes. ``import baitball`` itself therefore never imports Gymnasium (nor
costs its import time), and ``gymnasium.make("baitball/Hunt-v0")`` works in any process
that imported both, in either order. Gymnasium 1.x no longer loads plugin entry points,
hence the hook. :func:`register` does the registration directly.
"""

from __future__ import annotations

import sys

ENV_ID = "baitball/Hunt-v0"
ENTRY_POINT = "baitball.envs.gym_env:HuntEnv"
VECTOR_ENTRY_POINT = "baitball.envs.vector_env:HuntVectorEnv"


def register() -> None:
    """Register ``baitball/Hunt-v0`` (and its vector entry point); idempotent."""
    import gymnasium

    if ENV_ID not in gymnasium.registry:
        gymnasium.register(id=ENV_ID, entry_point=ENTRY_POINT,
                           vector_entry_point=VECTOR_ENTRY_POINT)


class _Loader:
    """Runs Gymnasium's own loader, then registers the environment."""

    def __init__(self, inner):
        self.inner = inner

    def create_module(self, spec):
        return self.inner.create_module(spec)

    def exec_module(self, module):
        # hand the module back to its real loader before it runs
        module.__loader__ = self.inner
        if module.__spec__ is not None:
            module.__spec__.loader = self.inner
        self.inner.exec_module(module)
        try:
            register()
        except Exception as exc:  # never break the user's import of gymnasium
            import warnings
            warnings.warn(f"baitball: could not register {ENV_ID} ({exc})", stacklevel=2)


class _GymnasiumHook:
    """A meta-path finder that fires once, on the import of ``gymnasium``."""

    def find_spec(self, name, path=None, target=None):
        if name != "gymnasium":
            return None
        remove_hook()
        import importlib.util

        spec = importlib.util.find_spec(name)
        if spec is not None and spec.loader is not None and hasattr(spec.loader, "exec_module"):
            spec.loader = _Loader(spec.loader)
        return spec


def remove_hook() -> None:
    """Remove the pending import hook, if any."""
    sys.meta_path[:] = [f for f in sys.meta_path if type(f).__name__ != "_GymnasiumHook"]


def register_when_gymnasium_loads() -> None:
    """Register now if Gymnasium is imported, else on its first import."""
    if "gymnasium" in sys.modules:
        try:
            register()
        except Exception as exc:
            import warnings
            warnings.warn(f"baitball: could not register {ENV_ID} ({exc})", stacklevel=2)
        return
    if not any(type(f).__name__ == "_GymnasiumHook" for f in sys.meta_path):
        sys.meta_path.insert(0, _GymnasiumHook())
