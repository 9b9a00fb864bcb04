sim:
  dt: 0.6
