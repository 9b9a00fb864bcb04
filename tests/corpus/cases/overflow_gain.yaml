# a gain that squares past float64: 1e200 * 1e200
controller:
  paper:
    k1: 1.0e200
