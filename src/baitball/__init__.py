"""baitball: a UAV swarm under attack by a pod of cooperating predator UAVs."""

__version__ = "0.1.0"
