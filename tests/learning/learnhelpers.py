"""Shared settings of the learning tests: small, quick episodes."""

#: 6 prey, 3 predators, point-mass, 12 s
SMALL = {"sim.mode": "point-mass", "sim.t_max": 12.0, "prey.count": 6,
         "predators.count": 3, "prey.start.cols": 3, "predators.start.cols": 3}
