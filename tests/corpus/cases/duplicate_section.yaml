sim:
  dt: 0.1
prey:
  count: 8
sim:
  mode: point-mass
