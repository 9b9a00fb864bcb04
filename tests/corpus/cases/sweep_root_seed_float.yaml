seeds: 2
root_seed: 1.5
