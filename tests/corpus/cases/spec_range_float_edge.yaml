seeds: 1
random: {samples: 3, ranges: {predators.lambda: {uniform: [-1.7976931348623157e308, 1.7976931348623157e308]}}}
