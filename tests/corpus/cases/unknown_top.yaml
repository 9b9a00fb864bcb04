simulation:
  dt: 0.1
