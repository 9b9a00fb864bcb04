# valid (the grids fit in the arena), but no machine holds the N x P arrays: refused in
# one line
prey:
  count: 1000000
  start: {center: [-4.0, 0.0], spacing: 0.005, cols: null}
predators:
  count: 100000
  start: {center: [5.0, 0.0], spacing: 0.005, cols: null}
