seeds: 1
random: {samples: 3, ranges: {predators.count: {integers: [0, 99999999999999999999999]}}}
