controller:
  jiang-nijmeijer:
    gama: 2.0
