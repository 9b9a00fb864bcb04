"""baitball: a UAV swarm under attack by a pod of cooperating predator UAVs."""

__version__ = "0.1.0"

# Gymnasium id baitball/Hunt-v0: registered when gymnasium is (or gets) imported; this
# line imports neither gymnasium nor numpy (see baitball/envs/registration.py).
from .envs.registration import register_when_gymnasium_loads as _register_envs  # noqa: E402

_register_envs()
