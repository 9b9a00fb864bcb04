sim:
  dt: [0.1,
