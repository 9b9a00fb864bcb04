base:
  set: {sim.mode: point-mass, sim.t_max: 2, prey.count: 3, predators.count: 1}
seeds: 2
