"""baitball: a UAV swarm under attack by a pod of cooperating predator UAVs.

``import baitball`` is light: it imports neither numpy nor Gymnasium and installs no
import hook. ``import baitball.envs`` registers the Gymnasium id ``baitball/Hunt-v0``.
"""

__version__ = "0.1.0"
