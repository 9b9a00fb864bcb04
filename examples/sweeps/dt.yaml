# Do the results converge in dt? The paper preset at four navigation steps, both modes,
# the same 100 seeds at every point (docs/model.md, "dt"; scripts/dt_convergence.py prints
# the same table over seeds 0-99 without a sweep directory).
#   baitball sweep examples/sweeps/dt.yaml --out out/sweeps/dt --quiet
#   baitball report out/sweeps/dt
description: mean kills, escapes and t_end against dt, both modes
base:
  preset: paper
grid:
  sim.mode: [unicycle, point-mass]
  sim.dt: [0.2, 0.1, 0.05, 0.025]
seeds: 100
root_seed: 0
common_seeds: true
