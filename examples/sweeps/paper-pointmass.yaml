# The paper scenario in point-mass mode: pod size, prey weights and detection radius.
# 3 x 2 grid points x 4 random samples x 10 seeds = 240 runs (about 25 s on 2 cores).
#   baitball sweep examples/sweeps/paper-pointmass.yaml --out out/sweeps/paper-pointmass
#   baitball report out/sweeps/paper-pointmass
description: predator count and prey detection radius against the hunt's outcome
base:
  preset: paper
  set:
    sim.mode: point-mass
grid:
  predators.count: [4, 6, 8]
  prey.weights: [uniform, metropolis]
random:
  samples: 4
  ranges:
    prey.r_d: {uniform: [1.5, 2.4]}
seeds: 10
root_seed: 20240531
