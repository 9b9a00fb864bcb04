seeds: 1
grid:
  predators.count: [4, 5]
  predators:
    count: [6]
