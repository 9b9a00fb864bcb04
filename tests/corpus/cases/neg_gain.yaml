controller:
  paper:
    k1: -1.0
